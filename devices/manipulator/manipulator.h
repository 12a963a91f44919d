#pragma once
// The manipulator interface a real arm driver would implement (the paper's
// RV-E2 with its finger, and the arm that carries the range sensor), and the
// emulator that drives the simulated tabletop.

#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "devices/device_result.h"
#include "devices/physics/tabletop_physics.h"
#include "devices/scene/scene.h"

namespace hv::devices {

struct PushRequest {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< finger centre, world, outside every object
  Eigen::Vector2d direction{1.0, 0.0};              ///< horizontal
  double travel_after_contact_m = 0.02;
  double speed_m_s = 0.02;
  double max_force_n = 19.6;
};

struct PushRecord {
  std::vector<physics::PushSample> path;  ///< finger position and contact force, every 1 ms
  bool touched = false;
  bool blocked = false;  ///< the force limit stopped the finger
  double peak_force_n = 0.0;
  double travel_after_contact_m = 0.0;
  double duration_s = 0.0;  ///< approach and push, as a real finger would take
};

class Manipulator {
 public:
  virtual ~Manipulator() = default;
  /// Moves the sensor-carrying arm so that the sensor sits at `world_T_sensor`.
  virtual DeviceResult<Eigen::Isometry3d> MoveSensorTo(const Eigen::Isometry3d& world_T_sensor) = 0;
  /// Pushes; `during(t_s)` is called about every `frame_interval_s` while the
  /// finger moves (the observation camera is triggered from it).
  virtual DeviceResult<PushRecord> Push(const PushRequest& request, double frame_interval_s,
                                        const std::function<void(double t_s)>& during) = 0;
};

struct ManipulatorFaults {
  bool slipping_finger = false;
  bool time_out = false;
};

class EmulatedManipulator final : public Manipulator {
 public:
  /// `physics` must outlive the manipulator.
  explicit EmulatedManipulator(physics::TabletopPhysics* physics);

  DeviceResult<Eigen::Isometry3d> MoveSensorTo(const Eigen::Isometry3d& world_T_sensor) override;
  DeviceResult<PushRecord> Push(const PushRequest& request, double frame_interval_s,
                                const std::function<void(double t_s)>& during) override;

  /// Where the finger is while a push runs (for the camera), else nullopt.
  std::optional<Eigen::Vector3d> finger() const { return finger_; }
  /// Time a real robot would have spent moving and pushing so far.
  double robot_time_s() const { return robot_time_s_; }
  void set_faults(const ManipulatorFaults& faults);

  static constexpr double kReachM = 1.2;         ///< from the arm base under the table centre
  static constexpr double kMinHeightM = 0.05;    ///< the sensor never goes lower
  static constexpr double kMoveSpeedM_S = 0.25;  ///< arm travel speed between viewpoints

 private:
  physics::TabletopPhysics* physics_;
  std::optional<Eigen::Vector3d> finger_;
  Eigen::Vector3d sensor_at_{0.0, 0.0, 0.8};
  double robot_time_s_ = 0.0;
  bool time_out_ = false;
};

}  // namespace hv::devices
