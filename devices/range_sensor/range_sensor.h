#pragma once
// The range-sensor interface a real driver (a Cubicscope-like range finder)
// would implement, and its emulator. Frames: the sensor's optical frame has
// x right, y down, z forward along the optical axis; `world_T_sensor` maps
// sensor coordinates to world coordinates (z up).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "devices/device_result.h"
#include "devices/scene/scene.h"
#include "devices/world/solids.h"
#include "solver/core/sensor_data.h"

namespace hv::devices {

using hv::LookAt;
using hv::PinholeIntrinsics;
using hv::RangeImage;

class RangeSensor {
 public:
  virtual ~RangeSensor() = default;
  virtual PinholeIntrinsics intrinsics() const = 0;
  /// Captures one range image with the sensor placed at `world_T_sensor`.
  virtual DeviceResult<RangeImage> Capture(const Eigen::Isometry3d& world_T_sensor) = 0;
};

/// Faults that can be switched on at run time to test the pipeline.
struct RangeSensorFaults {
  double extra_dropout = 0.0;  ///< added to the scene's dropout, [0, 1]
  bool time_out = false;       ///< every capture fails as a device timeout
};

/// Ray-casts the world's boxes, cylinders and floor analytically, then adds
/// seeded Gaussian depth noise, quantises to the 0.1 mm of the 16-bit PNG
/// and drops pixels at random. Capture k of a sensor built with seed s always
/// gives the same image.
class EmulatedRangeSensor final : public RangeSensor {
 public:
  using WorldProvider = std::function<world::Snapshot()>;

  EmulatedRangeSensor(WorldProvider world, const scene::RangeSensorSettings& settings,
                      std::int64_t seed);

  PinholeIntrinsics intrinsics() const override { return intrinsics_; }
  DeviceResult<RangeImage> Capture(const Eigen::Isometry3d& world_T_sensor) override;

  void set_faults(const RangeSensorFaults& faults) { faults_ = faults; }

  /// Depth quantum of the 16-bit range PNG (tenths of a millimetre).
  static constexpr double kDepthQuantumM = 1e-4;
  /// Both fields of view; the Cubicscope's 512 x 242 makes its pixels non-square.
  static constexpr double kFieldOfViewRad = 50.0 * M_PI / 180.0;

 private:
  WorldProvider world_;
  scene::RangeSensorSettings settings_;
  PinholeIntrinsics intrinsics_;
  std::int64_t seed_;
  std::uint64_t captures_ = 0;
  RangeSensorFaults faults_;
};

/// The five viewpoints the emulators' manipulator uses on its own (hvemu):
/// "top" 0.8 m above the table centre, and "front" (+x), "rear" (-x),
/// "left" (+y), "right" (-y) 0.6 m out and 0.25 m up, looking at the centre.
/// nullopt for any other name.
std::optional<Eigen::Isometry3d> StandardViewpoint(const std::string& name);

}  // namespace hv::devices
