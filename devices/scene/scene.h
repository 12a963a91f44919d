#pragma once
// hv-scene/1 (../shared/spec/scene-format.md): the ground truth of a tabletop
// that the device emulators act on. The perception pipeline never reads it;
// accuracy tests compare the extracted model against it.
// Units SI; world frame x forward, y left, z up, floor top at z = 0.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/constraint_type.h"
#include "solver/core/footprint.h"

namespace hv::scene {

inline constexpr const char* kFormat = "hv-scene/1";
inline constexpr const char* kFloorId = "floor";
inline constexpr std::size_t kMaxObjects = 64;
/// Side gap under which two objects on the same parent count as touching.
inline constexpr double kAdjacencyGapM = 0.001;

struct Floor {
  Eigen::Vector2d size{0.6, 0.6};  ///< extent [sx, sy], centred on the origin, m
  double friction = 0.5;           ///< Coulomb coefficient for objects naming none
  bool operator==(const Floor& o) const { return size == o.size && friction == o.friction; }
};

struct Shape {
  enum class Type { kBox, kCylinder };
  Type type = Type::kBox;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  ///< boxes: [sx, sy, sz] in its own axes
  double radius = 0.0;                                 ///< cylinders
  double cylinder_height = 0.0;                        ///< cylinders

  static Shape Box(double sx, double sy, double sz);
  static Shape Cylinder(double radius, double height);
  double Height() const { return type == Type::kBox ? box_size.z() : cylinder_height; }
  double Volume() const;
  /// The horizontal cross-section with its centre at `center`, turned by `yaw`.
  Footprint FootprintAt(const Eigen::Vector2d& center, double yaw) const;
  bool operator==(const Shape& o) const;
};

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;  ///< rad about z
  bool operator==(const Pose2& o) const { return x == o.x && y == o.y && yaw == o.yaw; }
};

/// How the object is really held by its parent (Fig. 9 classes; never kUnknown).
struct TrueConstraint {
  ConstraintType type = ConstraintType::kFree;
  Interval bounded_x, bounded_y;  ///< bounded: world-axis offsets from the start position
  Eigen::Vector2d rail_direction{1.0, 0.0};    ///< rail: unit length (normalised on load)
  std::optional<Interval> rail_limits;         ///< rail: offsets along the direction
  std::optional<Eigen::Vector2d> axis_center;  ///< axis: world; default footprint centre
  bool operator==(const TrueConstraint& o) const;
};

struct Markers {
  bool automatic = true;                ///< "auto": 4 marks on the uncovered top face
  std::vector<Eigen::Vector2d> points;  ///< otherwise, in the object's top-face frame
  bool operator==(const Markers& o) const;
};

struct SceneObject {
  std::string id;
  Shape shape;
  std::string on = kFloorId;  ///< "floor" or another object's id
  Pose2 pose;
  double mass = 0.0;               ///< kg
  std::optional<double> friction;  ///< with its parent's top; none: the floor's
  TrueConstraint constraint;
  Markers markers;
  bool operator==(const SceneObject& o) const;
};

struct RangeSensorSettings {
  int width = 512;
  int height = 242;
  double noise_m = 0.0003;  ///< depth noise standard deviation
  double dropout = 0.0;     ///< fraction of pixels with no return
  bool operator==(const RangeSensorSettings& o) const;
};

struct CameraSettings {
  int width = 1280;
  int height = 960;
  double noise_dn = 2.0;  ///< grey levels of 255, standard deviation
  double blur_px = 0.7;   ///< Gaussian sigma
  bool operator==(const CameraSettings& o) const;
};

struct ManipulatorSettings {
  double max_force_n = 19.6;
  double push_distance_m = 0.02;  ///< finger travel after contact
  double push_speed_m_s = 0.02;
  bool operator==(const ManipulatorSettings& o) const;
};

/// Faults on demand (our extension of hv-scene/1, "devices": {"faults": ...};
/// docs/formats.md). Range dropout is `range_sensor.dropout`.
struct DeviceFaults {
  double occluded_marks = 0.0;   ///< share of the marks covered, [0, 1]
  bool slipping_finger = false;  ///< the finger has no grip on what it pushes
  bool range_sensor_timeout = false;
  bool camera_timeout = false;
  bool manipulator_timeout = false;
  bool Any() const;
  bool operator==(const DeviceFaults& o) const;
};

struct DeviceSettings {
  RangeSensorSettings range_sensor;
  CameraSettings camera;
  ManipulatorSettings manipulator;
  DeviceFaults faults;
  bool operator==(const DeviceSettings& o) const;
};

struct Scene {
  std::string name;
  Floor floor;
  std::vector<SceneObject> objects;
  DeviceSettings devices;
  std::optional<std::int64_t> seed;

  /// Index of the object with `id`, or nullopt ("floor" has none).
  std::optional<std::size_t> IndexOf(const std::string& id) const;
  /// Friction between object `i` and its parent, with the floor's as fallback.
  double FrictionOf(std::size_t i) const;
  /// Height of the base of object `i` (its parent's top), m. @pre a valid scene.
  double BaseHeight(std::size_t i) const;
  double TopHeight(std::size_t i) const { return BaseHeight(i) + objects[i].shape.Height(); }
  Footprint FootprintOf(std::size_t i) const;
  /// Seed of every random draw; 0 when the file names none.
  std::int64_t Seed() const { return seed.value_or(0); }

  bool operator==(const Scene& o) const;
  bool operator!=(const Scene& o) const { return !(*this == o); }
};

/// The scene `hvd` and `hvemu` use when none is given: the paper's cup on a
/// saucer beside a free block, on a 0.6 m table.
Scene DefaultScene();

}  // namespace hv::scene
