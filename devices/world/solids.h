#pragma once
// The solids of a scene at their current poses: what the sensors see. The
// physics (Simbody) will move them; the sensors only read this snapshot.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "devices/scene/scene.h"

namespace hv::world {

struct Solid {
  std::string id;
  scene::Shape shape;
  /// Body frame: origin at the centre of the base, z up the object's axis.
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  /// Mark centres painted on the top face, body frame (x, y; z = height).
  std::vector<Eigen::Vector2d> top_marks;
};

/// The table and what stands on it.
struct Snapshot {
  Eigen::Vector2d floor_size{0.6, 0.6};
  std::vector<Solid> solids;
};

/// Every object at its scene pose (base on its parent's top).
Snapshot SnapshotAtRest(const scene::Scene& scene);

struct RayHit {
  double distance = 0.0;  ///< along the unit ray direction, m
  int solid = -1;         ///< index into Snapshot::solids; -1 for the floor
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< world, outward
};

/// Casts rays against one snapshot. The inverse pose of every solid is
/// computed once here, not once per ray: a range image casts ~124k rays.
class RayCaster {
 public:
  explicit RayCaster(const Snapshot& world);

  /// The nearest hit of the ray origin + s * direction (s > 0, direction
  /// unit) against the floor's top and every solid, solved analytically;
  /// nullopt when it hits nothing.
  std::optional<RayHit> Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  /// The same, testing only the floor and the solids listed (indices into
  /// Snapshot::solids): for callers that have culled the rest.
  std::optional<RayHit> CastAmong(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                  const int* solids, int count) const;

  /// The eight corners of solid i's bounding box, world frame.
  std::array<Eigen::Vector3d, 8> BoundingCorners(int i) const;

 private:
  const Snapshot& world_;
  std::vector<Eigen::Isometry3d> body_T_world_;
  std::vector<int> all_;
};

}  // namespace hv::world
