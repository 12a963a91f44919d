#include "devices/range_sensor/range_sensor.h"

#include <cmath>
#include <random>

#include "solver/core/check.h"

namespace hv::devices {

PinholeIntrinsics PinholeIntrinsics::FromFieldOfView(int width, int height, double hfov_rad,
                                                     double vfov_rad) {
  HV_THROW_UNLESS(width > 0 && height > 0,
                  "image size must be positive, got " << width << " x " << height);
  HV_THROW_UNLESS(hfov_rad > 0 && hfov_rad < M_PI && vfov_rad > 0 && vfov_rad < M_PI,
                  "fields of view must be in (0, pi), got " << hfov_rad << ", " << vfov_rad);
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * hfov_rad);
  k.fy = 0.5 * height / std::tan(0.5 * vfov_rad);
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

Eigen::Vector3d PinholeIntrinsics::RayThrough(int u, int v) const {
  return {(u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1.0};
}

Eigen::Vector3d RangeImage::WorldPoint(int u, int v) const {
  return world_T_sensor * (intrinsics.RayThrough(u, v) * static_cast<double>(At(u, v)));
}

double RangeImage::ReturnFraction() const {
  if (depth_m.empty()) return 0.0;
  std::size_t n = 0;
  for (float d : depth_m) n += d > 0.0f;
  return static_cast<double>(n) / depth_m.size();
}

EmulatedRangeSensor::EmulatedRangeSensor(WorldProvider world,
                                         const scene::RangeSensorSettings& settings,
                                         std::int64_t seed)
    : world_(std::move(world)),
      settings_(settings),
      intrinsics_(PinholeIntrinsics::FromFieldOfView(settings.width, settings.height,
                                                     kFieldOfViewRad, kFieldOfViewRad)),
      seed_(seed) {}

DeviceResult<RangeImage> EmulatedRangeSensor::Capture(const Eigen::Isometry3d& world_T_sensor) {
  const std::uint64_t capture = captures_++;
  if (faults_.time_out)
    return DeviceResult<RangeImage>::Fail("range sensor: no answer within the timeout");
  const world::Snapshot world = world_();
  RangeImage img;
  img.intrinsics = intrinsics_;
  img.world_T_sensor = world_T_sensor;
  img.depth_m.assign(static_cast<std::size_t>(intrinsics_.width) * intrinsics_.height, 0.0f);

  // One stream per capture, so that capture k replays whatever came before.
  std::seed_seq seq{static_cast<std::uint64_t>(seed_), capture, std::uint64_t{0x52414e4745}};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> noise(0.0, settings_.noise_m);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double dropout = std::min(1.0, settings_.dropout + faults_.extra_dropout);

  const world::RayCaster caster(world);
  const Eigen::Vector3d origin = world_T_sensor.translation();
  const Eigen::Matrix3d rot = world_T_sensor.linear();
  for (int v = 0; v < intrinsics_.height; ++v) {
    for (int u = 0; u < intrinsics_.width; ++u) {
      const Eigen::Vector3d ray = intrinsics_.RayThrough(u, v);  // z = 1
      const double ray_len = ray.norm();
      const auto hit = caster.Cast(origin, rot * (ray / ray_len));
      // Draw the noise for every pixel, hit or not, so that one pixel's
      // draws do not depend on what the others saw.
      const double n = settings_.noise_m > 0 ? noise(rng) : 0.0;
      const bool dropped = unit(rng) < dropout;
      if (!hit || dropped) continue;
      const double z = hit->distance / ray_len + n;  // along the optical axis
      const double q = std::round(z / kDepthQuantumM) * kDepthQuantumM;
      if (q > 0.0 && q < 65535 * kDepthQuantumM) {
        img.depth_m[static_cast<std::size_t>(v) * intrinsics_.width + u] = static_cast<float>(q);
      }
    }
  }
  return {std::move(img), ""};
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  // Looking straight down, "up" in the image is world +x (the table's front).
  const Eigen::Vector3d up =
      std::abs(z.z()) > 0.999 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d x = z.cross(up).normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);                // image down
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

std::optional<Eigen::Isometry3d> StandardViewpoint(const std::string& name) {
  const Eigen::Vector3d centre(0, 0, 0);
  if (name == "top") return LookAt({0, 0, 0.8}, centre);
  if (name == "front") return LookAt({0.6, 0, 0.25}, centre);
  if (name == "rear") return LookAt({-0.6, 0, 0.25}, centre);
  if (name == "left") return LookAt({0, 0.6, 0.25}, centre);
  if (name == "right") return LookAt({0, -0.6, 0.25}, centre);
  return std::nullopt;
}

}  // namespace hv::devices
