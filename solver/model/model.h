#pragma once
// hv-model/1 (../shared/spec/model-format.md): the relational constraint graph
// of an observed scene (the paper's Fig. 6 and Fig. 10) and the evidence behind
// each arc. The system's product: what the daemon stores and serves, what the
// simulators run. Units SI, world frame z up. Unknown physical values are
// std::nullopt (null in JSON), never invented.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/constraint_type.h"
#include "solver/core/footprint.h"

namespace hv::model {

inline constexpr const char* kFormat = "hv-model/1";
inline constexpr const char* kFloorId = "FL";
inline constexpr const char* kFreeSpaceId = "FREE";

enum class NodeKind { kFloor, kFreeSpace, kObject };

/// One node. Geometry is meaningful for objects only, as last observed.
struct Node {
  std::string id;
  NodeKind kind = NodeKind::kObject;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  double top_height = 0.0;               ///< m above the floor
  double volume = 0.0;                   ///< m^3
  Polygon2 footprint;                    ///< world, counter-clockwise
  std::optional<double> mass;            ///< kg; an estimate when known
  std::optional<double> friction;        ///< Coulomb coefficient with the parent
  std::vector<Eigen::Vector3d> markers;  ///< mark centres seen on the top, world

  static Node Floor();
  static Node FreeSpace();
  bool operator==(const Node& o) const;
};

/// A support constraint with its parameters (fields by type, as in the spec).
struct Constraint {
  ConstraintType type = ConstraintType::kUnknown;
  double confidence = 0.0;                           ///< [0, 1]
  Eigen::Vector2d direction{1.0, 0.0};               ///< rail: unit length, sign arbitrary
  std::optional<Interval> rail_limits;               ///< rail: observed offsets along direction
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< axis: world
  Interval limits_x, limits_y;                       ///< bounded: world-axis offsets from the node
  std::optional<std::string> reason;                 ///< why it is unknown (or any caveat)
  /// free, bounded: the quasi-static push force of a slide, mu * m * g, N
  std::optional<double> friction_weight_n;
  bool operator==(const Constraint& o) const;
};

/// Rigid planar motion p' = R(theta) p + t.
struct Motion2 {
  double theta = 0.0;
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  std::optional<double> rms_residual_m;
  bool operator==(const Motion2& o) const;
};

/// One push made on an arc's child, and what was seen.
struct PushEvidence {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< finger contact, world
  Eigen::Vector2d direction{1.0, 0.0};              ///< unit
  double distance = 0.0;                            ///< finger travel after contact, m
  std::optional<double> peak_force_n;
  Motion2 motion;                          ///< of the child, world frame
  std::optional<Motion2> relative_motion;  ///< of the child relative to its parent
  bool operator==(const PushEvidence& o) const;
};

enum class ArcKind { kSupport, kAdjacent, kFree };

struct Arc {
  ArcKind kind = ArcKind::kSupport;
  // support: parent -> child; adjacent: a <-> b; free: child -> FREE.
  std::string parent, child, a, b;
  Constraint constraint;                 ///< support only
  std::optional<double> contact_height;  ///< support: height of the contact plane
  Polygon2 contact_polygon;              ///< support: contact region, world
  std::optional<Polygon2> free_space;    ///< support: where the child may move
  std::vector<PushEvidence> pushes;      ///< support: in order

  static Arc Support(std::string parent, std::string child);
  static Arc Adjacent(std::string a, std::string b);
  static Arc Free(std::string child);
  bool operator==(const Arc& o) const;
};

struct Model {
  std::string scene;
  std::int64_t version = 1;
  bool complete = false;
  std::vector<Node> nodes;
  std::vector<Arc> arcs;

  const Node* FindNode(const std::string& id) const;
  /// The support arc whose child is `id`, or nullptr.
  const Arc* SupportOf(const std::string& id) const;
  /// True when every support arc has a known constraint.
  bool AllSupportSettled() const;

  bool operator==(const Model& o) const;
  bool operator!=(const Model& o) const { return !(*this == o); }
};

}  // namespace hv::model
