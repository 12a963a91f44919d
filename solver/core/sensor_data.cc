#include "solver/core/sensor_data.h"

#include <cmath>

#include "solver/core/check.h"

namespace hv {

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

Eigen::Vector2d CameraFrame::Project(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d p = world_T_camera.inverse() * p_world;
  // Pixel (u, v) spans [u, u + 1): continuous coordinates put its centre at u + 0.5.
  return {intrinsics.fx * p.x() / p.z() + intrinsics.cx,
          intrinsics.fy * p.y() / p.z() + intrinsics.cy};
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

}  // namespace hv
