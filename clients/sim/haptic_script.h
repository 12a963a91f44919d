#pragma once
// hv-haptic/1 (../shared/spec/commands.md): a scripted virtual hand, the
// stand-in for a person at a force-feedback device.
//   {"format": "hv-haptic/1", "grasp_at": [x, y, z], "path": [[t, x, y, z], ...],
//    "stiffness": 500, "damping": 5}
// The hand closes on the object under `grasp_at` and moves through the
// waypoints, linearly in between; before the first it holds the first, after
// the last it holds the last.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace hv::sim {

struct HapticWaypoint {
  double t_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct HapticScript {
  Eigen::Vector3d grasp_at = Eigen::Vector3d::Zero();
  std::vector<HapticWaypoint> path;  ///< at least one; times non-decreasing
  double stiffness_n_m = 500.0;
  double damping_ns_m = 5.0;

  Eigen::Vector3d PositionAt(double t_s) const;
  Eigen::Vector3d VelocityAt(double t_s) const;
  double end_s() const { return path.back().t_s; }
};

/// @throws FormatError naming `source`, the JSON path and the rule.
HapticScript ParseHapticScript(const std::string& text, const std::string& source,
                               std::vector<std::string>* warnings = nullptr);
HapticScript LoadHapticScript(const std::string& path,
                              std::vector<std::string>* warnings = nullptr);

/// The hand of a real device would plug in here: where it is now.
class HandDevice {
 public:
  virtual ~HandDevice() = default;
  virtual Eigen::Vector3d Position(double t_s) = 0;
  virtual Eigen::Vector3d Velocity(double t_s) = 0;
  /// What the device should render (the opposite of the coupling force).
  virtual void Render(const Eigen::Vector3d& force_n) = 0;
};

/// An emulated device that plays a script and records the peak force.
class ScriptedHand final : public HandDevice {
 public:
  explicit ScriptedHand(HapticScript script) : script_(std::move(script)) {}
  Eigen::Vector3d Position(double t_s) override { return script_.PositionAt(t_s); }
  Eigen::Vector3d Velocity(double t_s) override { return script_.VelocityAt(t_s); }
  void Render(const Eigen::Vector3d& force_n) override {
    last_ = force_n;
    peak_ = std::max(peak_, force_n.norm());
  }
  const HapticScript& script() const { return script_; }
  double peak_force_n() const { return peak_; }
  const Eigen::Vector3d& last_force_n() const { return last_; }

 private:
  HapticScript script_;
  double peak_ = 0.0;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
};

}  // namespace hv::sim
