#include "solver/model/model.h"

#include <tuple>
#include <utility>

namespace hv::model {

Node Node::Floor() {
  Node n;
  n.id = kFloorId;
  n.kind = NodeKind::kFloor;
  return n;
}

Node Node::FreeSpace() {
  Node n;
  n.id = kFreeSpaceId;
  n.kind = NodeKind::kFreeSpace;
  return n;
}

bool Node::operator==(const Node& o) const {
  if (id != o.id || kind != o.kind) return false;
  if (kind != NodeKind::kObject) return true;
  return centroid == o.centroid && bbox_min == o.bbox_min && bbox_max == o.bbox_max &&
         top_height == o.top_height && volume == o.volume && footprint == o.footprint &&
         mass == o.mass && friction == o.friction && markers == o.markers;
}

bool Constraint::operator==(const Constraint& o) const {
  if (type != o.type || confidence != o.confidence || reason != o.reason ||
      friction_weight_n != o.friction_weight_n)
    return false;
  switch (type) {
    case ConstraintType::kRail:
      return direction == o.direction && rail_limits == o.rail_limits;
    case ConstraintType::kAxis:
      return center == o.center;
    case ConstraintType::kBounded:
      return limits_x == o.limits_x && limits_y == o.limits_y;
    default:
      return true;
  }
}

bool Motion2::operator==(const Motion2& o) const {
  return theta == o.theta && t == o.t && rms_residual_m == o.rms_residual_m;
}

bool PushEvidence::operator==(const PushEvidence& o) const {
  return point == o.point && direction == o.direction && distance == o.distance &&
         peak_force_n == o.peak_force_n && motion == o.motion &&
         relative_motion == o.relative_motion;
}

Arc Arc::Support(std::string parent, std::string child) {
  Arc a;
  a.kind = ArcKind::kSupport;
  a.parent = std::move(parent);
  a.child = std::move(child);
  return a;
}

Arc Arc::Adjacent(std::string a_id, std::string b_id) {
  Arc a;
  a.kind = ArcKind::kAdjacent;
  a.a = std::move(a_id);
  a.b = std::move(b_id);
  return a;
}

Arc Arc::Free(std::string child) {
  Arc a;
  a.kind = ArcKind::kFree;
  a.child = std::move(child);
  return a;
}

bool Arc::operator==(const Arc& o) const {
  if (kind != o.kind) return false;
  switch (kind) {
    case ArcKind::kSupport:
      return parent == o.parent && child == o.child && constraint == o.constraint &&
             contact_height == o.contact_height && contact_polygon == o.contact_polygon &&
             free_space == o.free_space && pushes == o.pushes;
    case ArcKind::kAdjacent:
      return a == o.a && b == o.b;
    case ArcKind::kFree:
      return child == o.child;
  }
  return false;
}

const Node* Model::FindNode(const std::string& id) const {
  for (const auto& n : nodes) {
    if (n.id == id) return &n;
  }
  return nullptr;
}

const Arc* Model::SupportOf(const std::string& id) const {
  for (const auto& a : arcs) {
    if (a.kind == ArcKind::kSupport && a.child == id) return &a;
  }
  return nullptr;
}

bool Model::AllSupportSettled() const {
  for (const auto& a : arcs) {
    if (a.kind == ArcKind::kSupport && a.constraint.type == ConstraintType::kUnknown) return false;
  }
  return true;
}

bool Model::operator==(const Model& o) const {
  return std::tie(scene, version, complete, nodes, arcs) ==
         std::tie(o.scene, o.version, o.complete, o.nodes, o.arcs);
}

}  // namespace hv::model
