#include "devices/rig/emulated_rig.h"

namespace hv::devices {

EmulatedRig::EmulatedRig(const scene::Scene& scene)
    : physics_(std::make_unique<physics::TabletopPhysics>(scene)),
      range_sensor_(std::make_unique<EmulatedRangeSensor>(
          [this] { return physics_->Snapshot(); }, scene.devices.range_sensor, scene.Seed())),
      camera_(std::make_unique<EmulatedCamera>([this] { return physics_->Snapshot(); },
                                               scene.devices.camera, scene.Seed())),
      manipulator_(std::make_unique<EmulatedManipulator>(physics_.get())) {
  camera_->set_finger([this] { return manipulator_->finger(); });
  SetFaults(scene.devices.faults);
}

void EmulatedRig::SetFaults(const scene::DeviceFaults& f) {
  range_sensor_->set_faults({0.0, f.range_sensor_timeout});
  camera_->set_faults({f.occluded_marks, f.camera_timeout});
  manipulator_->set_faults({f.slipping_finger, f.manipulator_timeout});
}

DeviceResult<WatchedPush> EmulatedRig::PushAndWatch(const PushRequest& request,
                                                    double frame_interval_s) {
  using Result = DeviceResult<WatchedPush>;
  WatchedPush out;
  std::string camera_error;
  auto grab = [&](double t) {
    auto f = camera_->Capture(t);
    if (f.ok()) {
      out.frames.push_back(std::move(*f.value));
    } else if (camera_error.empty()) {
      camera_error = f.error;
    }
  };
  grab(0.0);
  if (!camera_error.empty()) return Result::Fail(camera_error);
  auto push = manipulator_->Push(request, frame_interval_s, grab);
  if (!push.ok()) return Result::Fail(push.error);
  grab(push.value->duration_s);
  if (!camera_error.empty()) return Result::Fail(camera_error);
  out.push = std::move(*push.value);
  return {std::move(out), ""};
}

}  // namespace hv::devices
