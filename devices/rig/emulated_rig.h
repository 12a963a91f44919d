#pragma once
// The emulated robot cell: one simulated tabletop seen by the range sensor
// and the camera and pushed by the manipulator, all behind the interfaces a
// real driver would implement. It is the only holder of the truth; the
// pipeline talks to it through the three device interfaces.

#include <memory>
#include <vector>

#include "devices/camera/camera.h"
#include "devices/manipulator/manipulator.h"
#include "devices/physics/tabletop_physics.h"
#include "devices/range_sensor/range_sensor.h"
#include "devices/scene/scene.h"

namespace hv::devices {

/// A push and the camera frames taken while it ran.
struct WatchedPush {
  PushRecord push;
  std::vector<CameraFrame> frames;  ///< the first before the finger moves, the last after it stops
};

class EmulatedRig {
 public:
  /// @pre `scene` is valid. Applies the scene's fault settings.
  explicit EmulatedRig(const scene::Scene& scene);

  RangeSensor& range_sensor() { return *range_sensor_; }
  Camera& camera() { return *camera_; }
  Manipulator& manipulator() { return *manipulator_; }

  /// Faults at run time (replacing the scene's).
  void SetFaults(const scene::DeviceFaults& faults);

  /// Pushes and takes a camera frame before, every `frame_interval_s`
  /// during, and after the push. A camera failure fails the call.
  DeviceResult<WatchedPush> PushAndWatch(const PushRequest& request, double frame_interval_s = 0.1);

  /// The true state, for accuracy evaluation only: never for the pipeline.
  world::Snapshot TruthForEvaluation() const { return physics_->Snapshot(); }
  double robot_time_s() const { return manipulator_->robot_time_s(); }

 private:
  std::unique_ptr<physics::TabletopPhysics> physics_;
  std::unique_ptr<EmulatedRangeSensor> range_sensor_;
  std::unique_ptr<EmulatedCamera> camera_;
  std::unique_ptr<EmulatedManipulator> manipulator_;
  double range_dropout_ = 0.0;
};

}  // namespace hv::devices
