#include "devices/manipulator/manipulator.h"

#include <sstream>

namespace hv::devices {

EmulatedManipulator::EmulatedManipulator(physics::TabletopPhysics* physics) : physics_(physics) {}

void EmulatedManipulator::set_faults(const ManipulatorFaults& faults) {
  time_out_ = faults.time_out;
  physics_->set_faults({faults.slipping_finger});
}

DeviceResult<Eigen::Isometry3d> EmulatedManipulator::MoveSensorTo(
    const Eigen::Isometry3d& world_T_sensor) {
  using Result = DeviceResult<Eigen::Isometry3d>;
  if (time_out_) return Result::Fail("manipulator: no answer within the timeout");
  const Eigen::Vector3d p = world_T_sensor.translation();
  if (!p.allFinite() || !world_T_sensor.linear().allFinite())
    return Result::Fail("manipulator: the sensor pose must be finite");
  if (p.norm() > kReachM || p.z() < kMinHeightM) {
    std::ostringstream os;
    os << "manipulator: sensor pose (" << p.x() << ", " << p.y() << ", " << p.z()
       << ") is out of reach (within " << kReachM << " m of the table centre, at least "
       << kMinHeightM << " m up)";
    return Result::Fail(os.str());
  }
  robot_time_s_ += (p - sensor_at_).norm() / kMoveSpeedM_S;
  sensor_at_ = p;
  return {world_T_sensor, ""};
}

DeviceResult<PushRecord> EmulatedManipulator::Push(const PushRequest& r, double frame_interval_s,
                                                   const std::function<void(double t_s)>& during) {
  using Result = DeviceResult<PushRecord>;
  if (time_out_) return Result::Fail("manipulator: no answer within the timeout");
  physics::PushCommand c;
  c.start = r.start;
  c.direction = r.direction;
  c.travel_after_contact_m = r.travel_after_contact_m;
  c.speed_m_s = r.speed_m_s;
  c.max_force_n = r.max_force_n;
  auto observer = [&](double t, const world::Snapshot&, const Eigen::Vector3d& finger) {
    finger_ = finger;
    if (during) during(t);
  };
  const auto out = physics_->Push(c, during ? frame_interval_s : 0.0, observer);
  finger_.reset();
  if (!out.ok()) return Result::Fail(out.error);
  PushRecord rec;
  rec.path = out.value->samples;
  rec.touched = out.value->touched;
  rec.blocked = out.value->blocked;
  rec.peak_force_n = out.value->peak_force_n;
  rec.travel_after_contact_m = out.value->travel_after_contact_m;
  rec.duration_s = out.value->duration_s;
  robot_time_s_ += rec.duration_s;
  return {std::move(rec), ""};
}

}  // namespace hv::devices
