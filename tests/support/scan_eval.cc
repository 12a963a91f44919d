#include "tests/support/scan_eval.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <set>

#include "tests/support/truth.h"

namespace hv::testing {
namespace {

constexpr double kTouchM = 0.001;       // the spec's adjacency gap
constexpr double kMatchRadiusM = 0.02;  // a found object within 2 cm of an expected one is it

struct Expected {
  std::vector<std::size_t> members;  // scene object indices
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int parent = -1;  // expected group index; -1 floor
};

}  // namespace

bool ScanScore::AllRight(double tol, double min_iou) const {
  return found_objects == expected_objects && matched == expected_objects &&
         parents_right == matched && adjacency_right && free_arcs_right &&
         max_centroid_error_m <= tol && iou >= min_iou;
}

std::string ScanScore::Line(const std::string& name) const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%-24s objects=%d/%d merged=%d matched=%d parents=%d/%d adjacency=%s free=%s "
                "centroid_max_mm=%.2f "
                "centroid_mean_mm=%.2f iou=%.3f",
                name.c_str(), found_objects, expected_objects, merged_groups, matched,
                parents_right, matched, adjacency_right ? "ok" : "WRONG",
                free_arcs_right ? "ok" : "WRONG", 1e3 * max_centroid_error_m,
                1e3 * mean_centroid_error_m, iou);
  return buf;
}

ScanScore ScoreScan(const scene::Scene& s, const world::Snapshot& truth,
                    const scan::ScanOutput& scan) {
  ScanScore score;
  const std::size_t n = s.objects.size();
  // Group same-height touching neighbours on the same carrier (union-find).
  std::vector<std::size_t> root(n);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](std::size_t a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  const double voxel = scan.volume.voxel_m();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (s.objects[i].on == s.objects[j].on && std::abs(s.TopHeight(i) - s.TopHeight(j)) < voxel &&
          SignedSeparation(s.FootprintOf(i), s.FootprintOf(j)) < kTouchM)
        root[find(i)] = find(j);
  std::map<std::size_t, int> group_of_root;
  std::vector<Expected> expected;
  std::vector<int> group(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto [it, fresh] = group_of_root.emplace(find(i), static_cast<int>(expected.size()));
    if (fresh) expected.emplace_back();
    group[i] = it->second;
    expected[it->second].members.push_back(i);
  }
  for (auto& e : expected) {
    double vol = 0;
    for (std::size_t i : e.members) {
      const world::Solid& so = truth.solids[i];
      const double v = so.shape.Volume();
      e.centroid += v * (so.world_T_body * Eigen::Vector3d(0, 0, so.shape.Height() / 2));
      vol += v;
    }
    e.centroid /= vol;
    const auto parent = s.IndexOf(s.objects[e.members[0]].on);
    e.parent = parent ? group[*parent] : -1;
    score.merged_groups += e.members.size() > 1;
  }
  score.expected_objects = static_cast<int>(expected.size());

  // Found objects and their relations, from the model.
  const auto& m = scan.model;
  std::vector<const model::Node*> found;
  std::map<std::string, int> index_of;
  for (const auto& node : m.nodes) {
    if (node.kind != model::NodeKind::kObject) continue;
    index_of[node.id] = static_cast<int>(found.size());
    found.push_back(&node);
  }
  score.found_objects = static_cast<int>(found.size());
  // Greedy nearest matching within the radius.
  std::vector<int> match_of_expected(expected.size(), -1), match_of_found(found.size(), -1);
  for (std::size_t e = 0; e < expected.size(); ++e) {
    double best = kMatchRadiusM;
    for (std::size_t f = 0; f < found.size(); ++f) {
      const double d = (found[f]->centroid - expected[e].centroid).norm();
      if (match_of_found[f] < 0 && d < best) best = d, match_of_expected[e] = static_cast<int>(f);
    }
    if (match_of_expected[e] >= 0) match_of_found[match_of_expected[e]] = static_cast<int>(e);
  }
  double sum_err = 0;
  for (std::size_t e = 0; e < expected.size(); ++e) {
    const int f = match_of_expected[e];
    if (f < 0) continue;
    ++score.matched;
    const double err = (found[f]->centroid - expected[e].centroid).norm();
    sum_err += err;
    score.max_centroid_error_m = std::max(score.max_centroid_error_m, err);
    const model::Arc* support = m.SupportOf(found[f]->id);
    const int found_parent = support && support->parent != model::kFloorId
                                 ? match_of_found[index_of[support->parent]]
                                 : -1;
    const bool parent_is_floor = support && support->parent == model::kFloorId;
    if ((expected[e].parent < 0 && parent_is_floor) ||
        (expected[e].parent >= 0 && found_parent == expected[e].parent)) {
      ++score.parents_right;
    }
  }
  score.mean_centroid_error_m = score.matched ? sum_err / score.matched : 0.0;

  // Adjacency among expected groups vs found arcs (mapped through the match).
  std::set<std::pair<int, int>> want, got;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (group[i] != group[j] && s.objects[i].on == s.objects[j].on &&
          SignedSeparation(s.FootprintOf(i), s.FootprintOf(j)) < kTouchM)
        want.insert(std::minmax(group[i], group[j]));
  for (const auto& a : m.arcs) {
    if (a.kind != model::ArcKind::kAdjacent) continue;
    const int ea = match_of_found[index_of[a.a]], eb = match_of_found[index_of[a.b]];
    got.insert(std::minmax(ea, eb));
  }
  score.adjacency_right = want == got;
  // Free arcs: exactly the expected groups that carry nothing.
  std::set<int> carrying, free_found;
  for (const auto& e : expected)
    if (e.parent >= 0) carrying.insert(e.parent);
  for (const auto& a : m.arcs)
    if (a.kind == model::ArcKind::kFree) free_found.insert(match_of_found[index_of[a.child]]);
  std::set<int> free_want;
  for (std::size_t e = 0; e < expected.size(); ++e)
    if (!carrying.count(static_cast<int>(e))) free_want.insert(static_cast<int>(e));
  score.free_arcs_right = free_want == free_found;
  score.iou = BodyIoU(scan.volume, truth);
  return score;
}

}  // namespace hv::testing
