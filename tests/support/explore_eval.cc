#include "tests/support/explore_eval.h"

#include <cmath>
#include <map>

namespace hv::testing {
namespace {

constexpr double kMatchRadiusM = 0.02;

double Yaw(const Eigen::Isometry3d& x) { return std::atan2(x.linear()(1, 0), x.linear()(0, 0)); }

}  // namespace

bool ArcScore::Right(double rail_tol, double axis_tol) const {
  if (node_id.empty() || !parent_right || !type_right) return false;
  if (rail_direction_error_rad && *rail_direction_error_rad > rail_tol) return false;
  if (axis_center_error_m && *axis_center_error_m > axis_tol) return false;
  return true;
}

int ExploreScore::Right(double rail_tol, double axis_tol) const {
  int n = 0;
  for (const auto& a : arcs) n += a.Right(rail_tol, axis_tol);
  return n;
}

int ExploreScore::ConfidentlyWrong() const {
  int n = 0;
  for (const auto& a : arcs)
    n += !a.node_id.empty() && a.found != ConstraintType::kUnknown && !a.type_right &&
         a.confidence >= 0.9;
  return n;
}

ExploreScore ScoreExplore(const scene::Scene& s, const world::Snapshot& truth,
                          const model::Model& m, int pushes) {
  ExploreScore score;
  score.pushes = pushes;
  score.complete = m.complete;
  std::vector<const model::Node*> nodes;
  for (const auto& n : m.nodes)
    if (n.kind == model::NodeKind::kObject) nodes.push_back(&n);
  score.nodes = static_cast<int>(nodes.size());
  // True centroids now, greedy nearest matching.
  const std::size_t n = s.objects.size();
  std::vector<Eigen::Vector3d> centroid(n);
  for (std::size_t i = 0; i < n; ++i) {
    const world::Solid& so = truth.solids[i];
    centroid[i] = so.world_T_body * Eigen::Vector3d(0, 0, so.shape.Height() / 2);
  }
  const world::Snapshot at_rest = world::SnapshotAtRest(s);
  std::vector<int> node_of(n, -1);
  std::vector<bool> taken(nodes.size(), false);
  std::map<std::string, std::size_t> truth_of_node;
  for (std::size_t i = 0; i < n; ++i) {
    double best = kMatchRadiusM;
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const double d = (nodes[k]->centroid - centroid[i]).norm();
      if (!taken[k] && d < best) best = d, node_of[i] = static_cast<int>(k);
    }
    if (node_of[i] >= 0) {
      taken[node_of[i]] = true;
      truth_of_node[nodes[node_of[i]]->id] = i;
    }
  }
  score.extra_nodes = score.nodes - static_cast<int>(truth_of_node.size());
  for (std::size_t i = 0; i < n; ++i) {
    const scene::SceneObject& o = s.objects[i];
    ArcScore a;
    a.truth_id = o.id;
    a.truth = o.constraint.type;
    if (node_of[i] < 0) {
      score.arcs.push_back(a);
      continue;
    }
    const model::Node& node = *nodes[node_of[i]];
    a.node_id = node.id;
    const model::Arc* arc = m.SupportOf(node.id);
    if (!arc) {
      score.arcs.push_back(a);
      continue;
    }
    a.found = arc->constraint.type;
    a.confidence = arc->constraint.confidence;
    a.pushes = static_cast<int>(arc->pushes.size());
    const auto parent = s.IndexOf(o.on);
    if (!parent) {
      a.parent_right = arc->parent == model::kFloorId;
    } else {
      auto it = truth_of_node.find(arc->parent);
      a.parent_right = it != truth_of_node.end() && it->second == *parent;
    }
    a.type_right = a.found == a.truth;
    if (a.truth == ConstraintType::kRail && a.found == ConstraintType::kRail) {
      // The true rail turns with its carrier.
      Eigen::Vector2d d = o.constraint.rail_direction;
      if (parent) {
        const double turned = Yaw(truth.solids[*parent].world_T_body) - s.objects[*parent].pose.yaw;
        d = Eigen::Rotation2Dd(turned) * d;
      }
      const double c = std::abs(d.normalized().dot(arc->constraint.direction.normalized()));
      a.rail_direction_error_rad = std::acos(std::min(1.0, c));
    }
    if (a.truth == ConstraintType::kFree && a.found == ConstraintType::kFree &&
        arc->constraint.friction_weight_n) {
      // What slides on the carrier's friction: the object and all it carries.
      double carried = 0.0;
      for (std::size_t j = 0; j < s.objects.size(); ++j)
        for (auto k = std::optional<std::size_t>(j); k; k = s.IndexOf(s.objects[*k].on))
          if (*k == i) carried += s.objects[j].mass;
      const double truth_n = s.FrictionOf(i) * carried * 9.81;
      a.friction_weight_ratio = *arc->constraint.friction_weight_n / truth_n;
    }
    if (a.truth == ConstraintType::kAxis && a.found == ConstraintType::kAxis) {
      // The pin stays where the scene puts it (default the footprint centre)
      // relative to the carrier, so it moves as the carrier moved.
      Eigen::Vector3d c0(o.pose.x, o.pose.y, 0);
      if (o.constraint.axis_center) c0.head<2>() = *o.constraint.axis_center;
      Eigen::Vector2d c = c0.head<2>();
      if (parent) {
        const Eigen::Isometry3d moved =
            truth.solids[*parent].world_T_body * at_rest.solids[*parent].world_T_body.inverse();
        c = (moved * c0).head<2>();
      }
      a.axis_center_error_m = (c - arc->constraint.center).norm();
    }
    score.arcs.push_back(a);
  }
  return score;
}

}  // namespace hv::testing
