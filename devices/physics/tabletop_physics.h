#pragma once
// The physically simulated tabletop: an hv-scene/1 scene as a Simbody system
// that the emulated manipulator pushes. Simbody stays inside the .cc.
//
// Model (docs/architecture.md, "The physics"): each object is a body
// mobilised relative to what carries it, so it rides on its carrier:
//   free    -> Planar (theta, x, y) on the parent's top
//   bounded -> Planar with linear stops at its limits
//   rail    -> Slider along the direction, with stops at its limits
//   axis    -> Pin about the vertical axis through its centre
//   fixed   -> Weld
// Friction with the parent is regularised Coulomb, integrated over a grid of
// patches under the footprint with the weight the object carries (so an
// off-centre push turns what it slides). Objects on the same parent push each
// other through penalty contact along their sides; the finger is a vertical
// cylinder moving at the set speed, in penalty contact with friction.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "devices/device_result.h"
#include "devices/scene/scene.h"
#include "devices/world/solids.h"

namespace hv::physics {

struct PushCommand {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< finger centre, world; outside every object
  Eigen::Vector2d direction{1.0, 0.0};              ///< horizontal, any length > 0
  double travel_after_contact_m = 0.02;
  double speed_m_s = 0.02;
  double max_force_n = 19.6;
  double max_approach_m = 0.5;  ///< give up when nothing is touched within this travel
};

struct PushSample {
  double t_s = 0.0;
  Eigen::Vector3d finger = Eigen::Vector3d::Zero();  ///< finger centre, world
  double force_n = 0.0;                              ///< contact force on the finger
};

/// True world motion of one object over the push: p' = R(theta) p + t.
struct ObjectMotion {
  std::string id;
  double theta = 0.0;
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
};

struct PushOutcome {
  bool touched = false;  ///< the finger met an object
  bool blocked = false;  ///< the force limit stopped the finger
  double peak_force_n = 0.0;
  double travel_after_contact_m = 0.0;
  double approach_m = 0.0;            ///< free travel before the simulation starts (nothing moves)
  std::vector<PushSample> samples;    ///< every 1 ms from just before contact
  std::vector<ObjectMotion> motions;  ///< every object, scene order
  double simulated_s = 0.0;           ///< time integrated by Simbody
  double duration_s = 0.0;            ///< what the push takes a real finger: approach + simulated
};

struct PhysicsFaults {
  bool slipping_finger = false;  ///< the finger loses its friction on the object
};

class TabletopPhysics {
 public:
  /// @pre `scene` is valid (ValidateScene).
  explicit TabletopPhysics(const scene::Scene& scene);
  ~TabletopPhysics();
  TabletopPhysics(const TabletopPhysics&) = delete;
  TabletopPhysics& operator=(const TabletopPhysics&) = delete;

  /// Every object at its current pose.
  world::Snapshot Snapshot() const;

  /// Called every `frame_interval_s` of simulated time during a push.
  using FrameObserver =
      std::function<void(double t_s, const world::Snapshot&, const Eigen::Vector3d& finger)>;

  /// Moves the finger from `start` along `direction` until it touches, then
  /// `travel_after_contact_m` further unless the force limit stops it first;
  /// then lets the objects settle. The state carries over to the next push.
  devices::DeviceResult<PushOutcome> Push(const PushCommand& command, double frame_interval_s = 0.0,
                                          const FrameObserver& observer = nullptr);

  void set_faults(const PhysicsFaults& faults);

  static constexpr double kFingerRadiusM = 0.005;
  static constexpr double kGravity = 9.81;

  struct Impl;  ///< Simbody system and contact model, in the .cc

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hv::physics
