#include "solver/learn/model_update.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "solver/core/footprint.h"
#include "solver/decompose/decompose.h"

namespace hv::learn {
namespace {

void BoxOf(const Polygon2& fp, model::Node* n) {
  if (fp.empty()) return;
  Eigen::Vector2d lo = fp[0], hi = fp[0];
  for (const auto& p : fp) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  n->bbox_min.head<2>() = lo;
  n->bbox_max.head<2>() = hi;
}

// Two objects whose bases lie this near stand on the same base.
constexpr double kSameBaseM = 0.003;

model::Node* ObjectNode(model::Model* m, const std::string& id) {
  for (auto& n : m->nodes)
    if (n.id == id && n.kind == model::NodeKind::kObject) return &n;
  return nullptr;
}

model::Arc* SupportArcOf(model::Model* m, const std::string& child) {
  for (auto& a : m->arcs)
    if (a.kind == model::ArcKind::kSupport && a.child == child) return &a;
  return nullptr;
}

// An object that carries nothing can be picked up (a free arc); one that
// carries cannot.
void MatchFreeArc(model::Model* m, const std::string& id) {
  const bool carries = std::any_of(m->arcs.begin(), m->arcs.end(), [&](const model::Arc& a) {
    return a.kind == model::ArcKind::kSupport && a.parent == id;
  });
  m->arcs.erase(std::remove_if(m->arcs.begin(), m->arcs.end(),
                               [&](const model::Arc& a) {
                                 return carries && a.kind == model::ArcKind::kFree && a.child == id;
                               }),
                m->arcs.end());
  const bool free = std::any_of(m->arcs.begin(), m->arcs.end(), [&](const model::Arc& a) {
    return a.kind == model::ArcKind::kFree && a.child == id;
  });
  if (!carries && !free) m->arcs.push_back(model::Arc::Free(id));
}

// Drops the adjacency arcs of `id` that `drop` says to.
template <typename F>
void DropAdjacent(model::Model* m, const std::string& id, F drop) {
  m->arcs.erase(std::remove_if(m->arcs.begin(), m->arcs.end(),
                               [&](const model::Arc& a) {
                                 return a.kind == model::ArcKind::kAdjacent &&
                                        (a.a == id || a.b == id) && drop(a.a == id ? a.b : a.a);
                               }),
                m->arcs.end());
}

std::string NextObjectId(const model::Model& m) {
  int top = 0;
  for (const auto& n : m.nodes)
    if (n.id.size() > 1 && n.id[0] == 'o') top = std::max(top, std::atoi(n.id.c_str() + 1));
  return "o" + std::to_string(top + 1);
}

}  // namespace

Polygon2 MovePolygon(const Polygon2& poly, const model::Motion2& m) {
  Polygon2 out;
  out.reserve(poly.size());
  for (const auto& p : poly) out.push_back(motion::Apply(m, p));
  return out;
}

void MoveNode(model::Node* n, const model::Motion2& m) {
  const Eigen::Vector2d c = motion::Apply(m, n->centroid.head<2>());
  n->centroid.head<2>() = c;
  n->footprint = MovePolygon(n->footprint, m);
  BoxOf(n->footprint, n);
  for (auto& mk : n->markers) mk.head<2>() = motion::Apply(m, mk.head<2>());
}

std::optional<std::vector<std::size_t>> FindSecondMotion(const motion::Points2& before,
                                                         const motion::Points2& after,
                                                         const SecondMotionOptions& o) {
  const std::size_t n = before.size();
  if (n < 4 || after.size() != n || !(o.sigma_m > 0)) return std::nullopt;
  auto chi2_of = [&](const model::Motion2& m, const std::vector<std::size_t>& idx) {
    double c = 0;
    for (std::size_t k : idx) c += (motion::Apply(m, before[k]) - after[k]).squaredNorm();
    return c / (o.sigma_m * o.sigma_m);
  };
  std::vector<std::size_t> all(n);
  for (std::size_t k = 0; k < n; ++k) all[k] = k;
  auto one = motion::FitClosedForm(before, after);
  if (!one.ok()) return std::nullopt;
  const double chi2_one = chi2_of(one.value->motion, all);
  // One rigid motion explains the marks (chi-square within 4 sigma of its mean).
  const double dof = 2.0 * n - 3;
  if (chi2_one < dof + 4 * std::sqrt(2 * dof)) return std::nullopt;
  // A mark that moved far is known less well than a still one (heights,
  // calibration): its gate is 4 sigma of both errors.
  std::vector<double> gate(n);
  for (std::size_t k = 0; k < n; ++k)
    gate[k] = 4 * std::hypot(o.sigma_m, o.relative_error * (after[k] - before[k]).norm());
  auto miss = [&](const model::Motion2& m, std::size_t k) {
    return (motion::Apply(m, before[k]) - after[k]).norm();
  };
  // Every pair of marks proposes a motion; keep the one most marks follow.
  std::vector<std::size_t> best;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      auto f = motion::FitClosedForm({before[i], before[j]}, {after[i], after[j]});
      if (!f.ok()) continue;
      std::vector<std::size_t> in;
      for (std::size_t k = 0; k < n; ++k)
        if (miss(f.value->motion, k) <= gate[k]) in.push_back(k);
      if (in.size() > best.size()) best = in;
    }
  }
  if (best.size() < 2 || n - best.size() < 2) return std::nullopt;
  std::vector<std::size_t> rest;
  for (std::size_t k = 0; k < n; ++k)
    if (std::find(best.begin(), best.end(), k) == best.end()) rest.push_back(k);
  auto fit_of = [&](const std::vector<std::size_t>& idx) {
    motion::Points2 b, a;
    for (std::size_t k : idx) {
      b.push_back(before[k]);
      a.push_back(after[k]);
    }
    return motion::FitClosedForm(b, a);
  };
  auto fa = fit_of(best), fb = fit_of(rest);
  if (!fa.ok() || !fb.ok()) return std::nullopt;
  // Two bodies must explain the marks much better than one: three more
  // parameters (BIC), both groups rigid within their gates, and the rest
  // distinctly off the first group's motion.
  const double chi2_two = chi2_of(fa.value->motion, best) + chi2_of(fb.value->motion, rest);
  // The rest's gate is of its farthest mark: a rigid fit spreads the error.
  double rest_moved = 0, parted = 0;
  for (std::size_t k : rest) {
    rest_moved = std::max(rest_moved, (after[k] - before[k]).norm());
    parted = std::max(parted, miss(fa.value->motion, k));
  }
  const double rest_gate = 4 * std::hypot(o.sigma_m, o.relative_error * rest_moved);
  for (std::size_t k : rest)
    if (miss(fb.value->motion, k) > rest_gate) return std::nullopt;
  // Two bodies that touch move alike where they touch: it is the farthest
  // mark that shows them apart.
  if (parted < o.distinct_m) return std::nullopt;
  if (chi2_one - chi2_two < 3 * std::log(2.0 * n) + 10) return std::nullopt;
  return best;
}

Result<SplitOutcome> SplitNode(model::Model* m, const std::string& id, const motion::Points2& a,
                               const motion::Points2& b) {
  using R = Result<SplitOutcome>;
  auto node_it = std::find_if(m->nodes.begin(), m->nodes.end(),
                              [&](const model::Node& n) { return n.id == id; });
  if (node_it == m->nodes.end() || node_it->kind != model::NodeKind::kObject)
    return R::Fail("split: no object \"" + id + "\"");
  if (a.size() < 2 || b.size() < 2) return R::Fail("split: each part needs two marks");
  // The separating line: two touching objects meet at a face, so first the
  // footprint's own edge directions, and only if none separates the marks, the
  // line with the widest margin (directions every half degree).
  double best_margin = -std::numeric_limits<double>::infinity();
  Eigen::Vector2d normal(1, 0);
  double offset = 0;
  auto try_normal = [&](const Eigen::Vector2d& u) {
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector2d v = sign * u;
      double amax = -std::numeric_limits<double>::infinity(),
             bmin = std::numeric_limits<double>::infinity();
      for (const auto& p : a) amax = std::max(amax, v.dot(p));
      for (const auto& p : b) bmin = std::min(bmin, v.dot(p));
      if (bmin - amax > best_margin) {
        best_margin = bmin - amax;
        normal = v;
        offset = 0.5 * (amax + bmin);
      }
    }
  };
  const Polygon2& fp = node_it->footprint;
  for (std::size_t i = 0; i < fp.size(); ++i) {
    const Eigen::Vector2d e = fp[(i + 1) % fp.size()] - fp[i];
    if (e.norm() > 0.005) try_normal(Eigen::Vector2d(e.y(), -e.x()).normalized());
  }
  if (best_margin <= 0) {
    for (int k = 0; k < 360; ++k)
      try_normal(Eigen::Vector2d(std::cos(M_PI * k / 360.0), std::sin(M_PI * k / 360.0)));
  }
  if (best_margin <= 0) return R::Fail("split: no straight line separates the two mark groups");

  model::Node old = *node_it;
  model::Node na = old, nb = old;
  nb.id = NextObjectId(*m);
  na.footprint = decompose::ClipToHalfPlane(old.footprint, normal, offset);
  nb.footprint = decompose::ClipToHalfPlane(old.footprint, -normal, -offset);
  if (na.footprint.size() < 3 || nb.footprint.size() < 3)
    return R::Fail("split: the separating line misses the footprint");
  const double area = std::abs(SignedArea(old.footprint));
  for (model::Node* n : {&na, &nb}) {
    const double share = area > 0 ? std::abs(SignedArea(n->footprint)) / area : 0.5;
    n->volume = old.volume * share;
    n->centroid.head<2>() = PolygonCentroid(n->footprint);
    BoxOf(n->footprint, n);
    n->markers.clear();
    n->mass.reset();
  }
  for (const auto& mk : old.markers)
    (normal.dot(mk.head<2>()) <= offset ? na : nb).markers.push_back(mk);
  *node_it = na;
  m->nodes.push_back(nb);

  // Arcs: the support arc is copied; children and neighbours go to the part
  // they lie over or nearest.
  auto side_of = [&](const Eigen::Vector2d& p) { return normal.dot(p) <= offset ? na.id : nb.id; };
  std::vector<model::Arc> added;
  for (auto& arc : m->arcs) {
    if (arc.kind == model::ArcKind::kSupport && arc.child == id) {
      model::Arc copy = arc;
      copy.child = nb.id;
      copy.contact_polygon = decompose::ClipToHalfPlane(arc.contact_polygon, -normal, -offset);
      arc.contact_polygon = decompose::ClipToHalfPlane(arc.contact_polygon, normal, offset);
      added.push_back(copy);
    } else if (arc.kind == model::ArcKind::kSupport && arc.parent == id) {
      const model::Node* child = m->FindNode(arc.child);
      if (child) arc.parent = side_of(child->centroid.head<2>());
    } else if (arc.kind == model::ArcKind::kAdjacent && (arc.a == id || arc.b == id)) {
      const std::string other = arc.a == id ? arc.b : arc.a;
      const model::Node* o = m->FindNode(other);
      const std::string part = o ? side_of(o->centroid.head<2>()) : na.id;
      (arc.a == id ? arc.a : arc.b) = part;
    }
  }
  for (auto& arc : added) m->arcs.push_back(arc);
  m->arcs.push_back(model::Arc::Adjacent(na.id, nb.id));
  // Free arcs: a part that nothing stands on can be picked up.
  m->arcs.erase(std::remove_if(m->arcs.begin(), m->arcs.end(),
                               [&](const model::Arc& x) {
                                 return x.kind == model::ArcKind::kFree && x.child == id;
                               }),
                m->arcs.end());
  for (const std::string& part : {na.id, nb.id}) {
    bool carries = false;
    for (const auto& arc : m->arcs)
      carries = carries || (arc.kind == model::ArcKind::kSupport && arc.parent == part);
    if (!carries) m->arcs.push_back(model::Arc::Free(part));
  }
  return R::Ok({na.id, nb.id});
}

bool LeftBehindOptions::IsValid(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(inside_m >= 0) || !(clear_m >= 0) || !(neighbour_top_m >= 0))
    return bad("left_behind: margins must be >= 0");
  if (!(part_min_m > 0)) return bad("left_behind: part_min_m must be > 0");
  if (min_returns < 1) return bad("left_behind: min_returns must be >= 1");
  if (!(min_share > 0 && min_share <= 1)) return bad("left_behind: min_share must be in (0, 1]");
  if (!(spread_m > 0)) return bad("left_behind: spread_m must be > 0");
  return true;
}

namespace {

// A range return clear of every other object: of its footprint, and of its
// top's height near it (see LeftBehindOptions::neighbour_top_m).
bool ClearOfOthers(const std::vector<Neighbour>& others, const Eigen::Vector3d& q,
                   const LeftBehindOptions& o) {
  return std::all_of(others.begin(), others.end(), [&](const Neighbour& other) {
    if (other.footprint.size() < 3) return true;
    const double d = DistanceToPolygon(other.footprint, q.head<2>());
    return d > o.clear_m && (q.z() > other.top_m + o.spread_m || d > o.neighbour_top_m);
  });
}

// Calls `f` with every return of `after` where an object was (`was`, inside
// its outline's error) and no longer is (clear of `now` and of `others`).
template <typename F>
void ForEachVacatedReturn(const RangeImage& after, const Polygon2& was, const Polygon2& now,
                          const std::vector<Neighbour>& others, const LeftBehindOptions& o, F f) {
  const int w = after.intrinsics.width, h = after.intrinsics.height;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!after.HasReturn(u, v)) continue;
      const Eigen::Vector3d q = after.WorldPoint(u, v);
      const Eigen::Vector2d p = q.head<2>();
      if (!PolygonContains(was, p) || DistanceToOutline(was, p) < o.inside_m ||
          (now.size() >= 3 && DistanceToPolygon(now, p) <= o.clear_m) ||
          !ClearOfOthers(others, q, o))
        continue;
      f(q);
    }
  }
}

}  // namespace

std::optional<LeftBehind> FindLeftBehind(const RangeImage& after, const Polygon2& was,
                                         const Polygon2& now, double base_m, double top_m,
                                         const std::vector<Neighbour>& others,
                                         const LeftBehindOptions& o) {
  if (was.size() < 3 || !(top_m - base_m > 2 * o.part_min_m)) return std::nullopt;
  LeftBehind found;
  std::vector<double> heights;
  ForEachVacatedReturn(after, was, now, others, o, [&](const Eigen::Vector3d& q) {
    ++found.vacated;
    if (q.z() > base_m + o.part_min_m && q.z() < top_m - o.part_min_m) heights.push_back(q.z());
  });
  // The lower layer's top is where most of them stand at one height; its
  // sides, seen aslant, spread over every height below it (random-49 at 1x:
  // 62 of 145 returns in the top's band, the rest down its side).
  std::sort(heights.begin(), heights.end());
  std::size_t best = 0, from = 0;
  for (std::size_t lo = 0, hi = 0; lo < heights.size(); ++lo) {
    while (hi < heights.size() && heights[hi] <= heights[lo] + 2 * o.spread_m) ++hi;
    if (hi - lo > best) best = hi - lo, from = lo;
  }
  if (static_cast<int>(best) < o.min_returns || best < o.min_share * heights.size())
    return std::nullopt;
  found.returns = static_cast<int>(best);
  found.top_m = heights[from + best / 2];
  return found;
}

UnderChild LookUnderChild(const RangeImage& after, const Polygon2& was, const Polygon2& now,
                          const Polygon2& carrier, double carrier_top_m,
                          const std::vector<Neighbour>& others, const LeftBehindOptions& o) {
  UnderChild seen;
  if (was.size() < 3 || carrier.size() < 3) return seen;
  ForEachVacatedReturn(after, was, now, others, o, [&](const Eigen::Vector3d& q) {
    const Eigen::Vector2d p = q.head<2>();
    if (!PolygonContains(carrier, p) || DistanceToOutline(carrier, p) < o.inside_m) return;
    if (std::abs(q.z() - carrier_top_m) <= o.spread_m) ++seen.on_top;
    if (q.z() < carrier_top_m - o.part_min_m) ++seen.below;
  });
  return seen;
}

Result<bool> TakeLowerPart(model::Model* m, const std::string& child, const Polygon2& was) {
  using R = Result<bool>;
  model::Node* node = ObjectNode(m, child);
  model::Arc* arc = SupportArcOf(m, child);
  if (!node || !arc)
    return R::Fail("take lower part: no object \"" + child + "\" with a support arc");
  const std::string carrier_id = arc->parent;
  model::Node* carrier = ObjectNode(m, carrier_id);
  model::Arc* carrier_arc = SupportArcOf(m, carrier_id);
  if (!carrier || !carrier_arc)
    return R::Fail("take lower part: \"" + child + "\" does not stand on an object");
  if (was.size() < 3) return R::Fail("take lower part: the footprint has under 3 corners");
  // What stays of the carrier: the side of `was` facing its centroid.
  const Eigen::Vector2d n =
      (PolygonCentroid(was) - PolygonCentroid(carrier->footprint)).normalized();
  if (!n.allFinite()) return R::Fail("take lower part: the carrier lies under all of the child");
  double c = std::numeric_limits<double>::infinity();
  for (const auto& p : was) c = std::min(c, n.dot(p));
  const Polygon2 kept = decompose::ClipToHalfPlane(carrier->footprint, n, c);
  if (kept.size() < 3 || std::abs(SignedArea(kept)) < 1e-8)
    return R::Fail("take lower part: nothing of the carrier would stay");
  const double base = carrier->bbox_min.z(), top = node->top_height;
  const double carrier_height = carrier->top_height - base;
  node->volume += std::abs(SignedArea(node->footprint)) * (node->bbox_min.z() - base);
  node->bbox_min.z() = base;
  node->centroid.z() = 0.5 * (base + top);
  node->mass.reset();
  node->friction.reset();
  carrier->footprint = kept;
  BoxOf(kept, carrier);
  carrier->centroid.head<2>() = PolygonCentroid(kept);
  carrier->volume = std::abs(SignedArea(kept)) * carrier_height;
  carrier_arc->contact_polygon = kept;

  arc->parent = carrier_arc->parent;
  arc->contact_height = carrier_arc->contact_height;
  arc->free_space = carrier_arc->free_space;
  arc->contact_polygon = node->footprint;
  arc->constraint = model::Constraint{};
  arc->pushes.clear();
  // Its old neighbours stood on the carrier; it stands flush beside it now.
  DropAdjacent(m, child, [](const std::string&) { return true; });
  m->arcs.push_back(model::Arc::Adjacent(carrier_id, child));
  MatchFreeArc(m, carrier_id);
  return R::Ok(true);
}

Result<SplitOutcome> SplitUnder(model::Model* m, const std::string& id, const Polygon2& was,
                                double height_m) {
  using R = Result<SplitOutcome>;
  model::Node* upper = nullptr;
  for (auto& n : m->nodes)
    if (n.id == id && n.kind == model::NodeKind::kObject) upper = &n;
  if (!upper) return R::Fail("split: no object \"" + id + "\"");
  const double base = upper->bbox_min.z(), top = upper->top_height;
  if (!(height_m > base && height_m < top))
    return R::Fail("split: the layer's height is not between the object's base and top");
  if (was.size() < 3) return R::Fail("split: the lower layer's footprint has under 3 corners");
  auto arc_it = std::find_if(m->arcs.begin(), m->arcs.end(), [&](const model::Arc& a) {
    return a.kind == model::ArcKind::kSupport && a.child == id;
  });
  if (arc_it == m->arcs.end()) return R::Fail("split: \"" + id + "\" has no support arc");

  model::Node lower = *upper;
  lower.id = NextObjectId(*m);
  lower.footprint = was;
  BoxOf(was, &lower);
  lower.bbox_max.z() = height_m;
  lower.top_height = height_m;
  lower.centroid << PolygonCentroid(was), 0.5 * (base + height_m);
  lower.volume = std::abs(SignedArea(was)) * (height_m - base);
  lower.markers.clear();  // the camera saw only the upper layer's top
  lower.mass.reset();
  lower.friction.reset();
  upper->volume *= (top - height_m) / (top - base);
  upper->bbox_min.z() = height_m;
  upper->centroid.z() = 0.5 * (height_m + top);

  // The lower layer takes the old support arc's place; the upper stands on it.
  model::Arc below = *arc_it;
  below.child = lower.id;
  below.constraint = model::Constraint{};
  below.pushes.clear();
  below.contact_polygon = was;
  arc_it->parent = lower.id;
  arc_it->contact_height = height_m;
  arc_it->contact_polygon = upper->footprint;
  arc_it->free_space = was;  // the lower layer's top
  // Neighbours on the same base touch the lower layer.
  for (auto& arc : m->arcs) {
    if (arc.kind != model::ArcKind::kAdjacent || (arc.a != id && arc.b != id)) continue;
    const model::Node* other = m->FindNode(arc.a == id ? arc.b : arc.a);
    if (other && std::abs(other->bbox_min.z() - base) < kSameBaseM)
      (arc.a == id ? arc.a : arc.b) = lower.id;
  }
  m->nodes.push_back(lower);
  m->arcs.push_back(below);
  return R::Ok({id, lower.id});
}

// How far below the child's base a carrier's top may lie and still hold it
// (a voxel and a little).
constexpr double kStandOnToleranceM = 0.005;

Result<bool> StandOn(model::Model* m, const std::string& child, const std::string& carrier) {
  using R = Result<bool>;
  model::Node* upper = ObjectNode(m, child);
  model::Node* lower = ObjectNode(m, carrier);
  if (!upper || !lower || child == carrier)
    return R::Fail("stand on: \"" + child + "\" and \"" + carrier + "\" must be two objects");
  model::Arc* arc = SupportArcOf(m, child);
  if (!arc) return R::Fail("stand on: \"" + child + "\" has no support arc");
  if (arc->parent != model::kFloorId)
    return R::Fail("stand on: \"" + child + "\" does not stand on the floor");
  const double base = upper->bbox_min.z(), top = upper->top_height, h = lower->top_height;
  // (The scan may have seen the child's base at that top already, with no
  // carrier under it that it could tell.)
  if (!(h > base - kStandOnToleranceM && h < top))
    return R::Fail("stand on: \"" + carrier + "\"'s top is not between \"" + child +
                   "\"'s base and top");
  if (h > base) {
    upper->volume *= (top - h) / (top - base);
    upper->bbox_min.z() = h;
    upper->centroid.z() = 0.5 * (h + top);
  }
  upper->mass.reset();
  upper->friction.reset();
  // The scan left the carrier's volume under the child's overhang out (no
  // view saw it); it holds the child, so it is solid under its footprint. A
  // footprint that does not reach under the child's centroid is only what the
  // child left in view: as far as the model can tell, it reaches under all of
  // the child.
  if (!PolygonContains(lower->footprint, upper->centroid.head<2>())) {
    Polygon2 both = lower->footprint;
    both.insert(both.end(), upper->footprint.begin(), upper->footprint.end());
    lower->footprint = decompose::ConvexHull(both);
    BoxOf(lower->footprint, lower);
    if (model::Arc* below = SupportArcOf(m, carrier)) below->contact_polygon = lower->footprint;
  }
  const double z0 = lower->bbox_min.z(), z1 = lower->top_height;
  lower->centroid << PolygonCentroid(lower->footprint), 0.5 * (z0 + z1);
  lower->volume = std::max(lower->volume, std::abs(SignedArea(lower->footprint)) * (z1 - z0));
  arc->parent = carrier;
  arc->constraint = model::Constraint{};
  arc->pushes.clear();
  arc->contact_height = h;
  arc->contact_polygon = upper->footprint;
  arc->free_space = lower->footprint;  // the carrier's top
  // Its neighbours stood on the floor beside it; only what stands on the
  // carrier too may touch it now (random-1624: a cylinder the scan stood
  // beside its box kept a floor neighbour of the box, and the model broke the
  // rule that adjacent objects share a parent).
  std::set<std::string> on_carrier;
  for (const auto& a : m->arcs)
    if (a.kind == model::ArcKind::kSupport && a.parent == carrier) on_carrier.insert(a.child);
  DropAdjacent(m, child, [&](const std::string& other) { return !on_carrier.count(other); });
  MatchFreeArc(m, carrier);
  return R::Ok(true);
}

}  // namespace hv::learn
