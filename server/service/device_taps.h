#pragma once
// The devices as the daemon hands them to the jobs: each call goes to the
// real (or emulated) device, and what it returned is published: range images
// and camera frames for clients that want the raw data, and every device's
// status (ok, or the failure). Decorators behind the same interfaces, so the
// pipeline does not know they are there.

#include <cstdint>
#include <string>

#include "devices/camera/camera.h"
#include "devices/manipulator/manipulator.h"
#include "devices/range_sensor/range_sensor.h"
#include "server/dds/entity.h"

namespace hv::service {

/// Publishes DeviceStatus samples on one writer.
class DeviceStatusWriter {
 public:
  explicit DeviceStatusWriter(dds_entity_t writer) : writer_(writer) {}
  void Report(const std::string& device, const std::string& error, std::int64_t calls);

 private:
  dds_entity_t writer_;
};

class TappedRangeSensor final : public devices::RangeSensor {
 public:
  TappedRangeSensor(devices::RangeSensor& inner, dds_entity_t image_writer,
                    DeviceStatusWriter& status)
      : inner_(inner), writer_(image_writer), status_(status) {}
  PinholeIntrinsics intrinsics() const override { return inner_.intrinsics(); }
  devices::DeviceResult<RangeImage> Capture(const Eigen::Isometry3d& world_T_sensor) override;

 private:
  devices::RangeSensor& inner_;
  dds_entity_t writer_;
  DeviceStatusWriter& status_;
  std::int64_t calls_ = 0;
};

class TappedCamera final : public devices::Camera {
 public:
  TappedCamera(devices::Camera& inner, dds_entity_t frame_writer, DeviceStatusWriter& status)
      : inner_(inner), writer_(frame_writer), status_(status) {}
  PinholeIntrinsics intrinsics() const override { return inner_.intrinsics(); }
  Eigen::Isometry3d pose() const override { return inner_.pose(); }
  devices::DeviceResult<CameraFrame> Capture(double t_s) override;

 private:
  devices::Camera& inner_;
  dds_entity_t writer_;
  DeviceStatusWriter& status_;
  std::int64_t calls_ = 0;
};

class TappedManipulator final : public devices::Manipulator {
 public:
  TappedManipulator(devices::Manipulator& inner, DeviceStatusWriter& status)
      : inner_(inner), status_(status) {}
  devices::DeviceResult<Eigen::Isometry3d> MoveSensorTo(const Eigen::Isometry3d& pose) override;
  devices::DeviceResult<devices::PushRecord> Push(
      const devices::PushRequest& request, double frame_interval_s,
      const std::function<void(double t_s)>& during) override;

 private:
  devices::Manipulator& inner_;
  DeviceStatusWriter& status_;
  std::int64_t calls_ = 0;
};

}  // namespace hv::service
