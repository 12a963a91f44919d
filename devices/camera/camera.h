#pragma once
// The camera interface (a CCD camera above the table, as in the paper's
// section 5.3) and its emulator. Frames are 8-bit grey, row-major; OpenCV
// stays inside the .cc.

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "devices/device_result.h"
#include "devices/range_sensor/range_sensor.h"
#include "devices/scene/scene.h"
#include "devices/world/solids.h"

namespace hv::devices {

using hv::CameraFrame;

class Camera {
 public:
  virtual ~Camera() = default;
  virtual PinholeIntrinsics intrinsics() const = 0;
  virtual Eigen::Isometry3d pose() const = 0;
  virtual DeviceResult<CameraFrame> Capture(double t_s = 0.0) = 0;
};

struct CameraFaults {
  double occluded_mark_fraction =
      0.0;  ///< this share of the marks is covered (the same ones every frame)
  bool time_out = false;
};

/// Renders what a camera above the table sees: the table, each object's
/// sides and top at its current pose (painter's order by height), the 5 mm
/// marks (anti-aliased, sub-pixel), the finger when one is given; then a
/// Gaussian blur of `blur_px` and grey-level noise of `noise_dn`, seeded.
class EmulatedCamera final : public Camera {
 public:
  using WorldProvider = std::function<world::Snapshot()>;
  /// Where the finger is, or nullopt when it is away.
  using FingerProvider = std::function<std::optional<Eigen::Vector3d>()>;

  EmulatedCamera(WorldProvider world, const scene::CameraSettings& settings, std::int64_t seed,
                 Eigen::Isometry3d world_T_camera = DefaultPose());

  PinholeIntrinsics intrinsics() const override { return intrinsics_; }
  Eigen::Isometry3d pose() const override { return world_T_camera_; }
  DeviceResult<CameraFrame> Capture(double t_s = 0.0) override;
  /// Renders `world` (and the finger) directly: used for frames during a push.
  CameraFrame Render(const world::Snapshot& world, const std::optional<Eigen::Vector3d>& finger,
                     double t_s);

  void set_faults(const CameraFaults& faults) { faults_ = faults; }
  void set_finger(FingerProvider finger) { finger_ = std::move(finger); }

  /// 1.0 m above the table centre, looking down, image up = world +x.
  static Eigen::Isometry3d DefaultPose();
  /// Horizontal field of view; pixels are square.
  static constexpr double kHorizontalFovRad = 45.0 * M_PI / 180.0;

 private:
  WorldProvider world_;
  FingerProvider finger_;
  scene::CameraSettings settings_;
  PinholeIntrinsics intrinsics_;
  Eigen::Isometry3d world_T_camera_;
  std::int64_t seed_;
  std::uint64_t frames_ = 0;
  CameraFaults faults_;
  // The table and background never change: rendered once, fine and averaged
  // down, so each frame draws only around the objects (opaque to keep OpenCV
  // out of this header).
  struct StaticLayer;
  std::shared_ptr<StaticLayer> static_;
  // Sensor noise, drawn once for two frames' worth of pixels: each frame adds
  // the window of it that starts at an offset of its own (see Render).
  std::vector<float> noise_table_;
};

}  // namespace hv::devices
