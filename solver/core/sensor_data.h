#pragma once
// What the sensors return, as plain data: the contract between the devices
// (real or emulated) and the perception pipeline, which sees nothing else.
// Frames: a sensor's optical frame has x right, y down, z forward;
// `world_T_sensor` maps sensor coordinates to world coordinates (z up).

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

namespace hv {

/// A pinhole model; pixel (u, v) has its centre at (u + 0.5, v + 0.5).
struct PinholeIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0;  ///< focal lengths, px (may differ: non-square pixels)
  double cx = 0.0, cy = 0.0;  ///< principal point, px

  /// Intrinsics with the given fields of view about the image centre.
  static PinholeIntrinsics FromFieldOfView(int width, int height, double hfov_rad, double vfov_rad);
  /// The ray through the centre of pixel (u, v), sensor frame, with z = 1.
  Eigen::Vector3d RayThrough(int u, int v) const;
};

/// A depth image: depth along the optical axis (sensor z) in metres per
/// pixel, row-major; 0 marks a pixel with no return.
struct RangeImage {
  PinholeIntrinsics intrinsics;
  Eigen::Isometry3d world_T_sensor = Eigen::Isometry3d::Identity();
  std::vector<float> depth_m;

  float At(int u, int v) const {
    return depth_m[static_cast<std::size_t>(v) * intrinsics.width + u];
  }
  bool HasReturn(int u, int v) const { return At(u, v) > 0.0f; }
  /// The measured point of pixel (u, v) in the world. @pre HasReturn(u, v).
  Eigen::Vector3d WorldPoint(int u, int v) const;
  /// Fraction of pixels with a return.
  double ReturnFraction() const;
};

/// One camera image, 8-bit grey.
struct CameraFrame {
  PinholeIntrinsics intrinsics;
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();  ///< optical frame
  double t_s = 0.0;                ///< time of the frame (push time during a push)
  std::vector<std::uint8_t> grey;  ///< width * height, row-major

  std::uint8_t At(int u, int v) const {
    return grey[static_cast<std::size_t>(v) * intrinsics.width + u];
  }
  /// Pixel coordinates (centre of pixel (u, v) at (u + 0.5, v + 0.5)) of a world point.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_world) const;
};

/// The pose of a sensor at `eye` looking at `target`, image "down" towards
/// world -z (looking straight down, image "up" is world +x).
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace hv
