#include "solver/learn/push_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/decompose/decompose.h"
#include "solver/learn/model_update.h"

namespace hv::learn {
namespace {

struct Obstacle {
  std::string id;
  Polygon2 footprint;
  double apart_m = 0;  ///< from the pushed object's footprint before the push
};

double Distance(const Polygon2& poly, const Eigen::Vector2d& p, Eigen::Vector2d* on = nullptr) {
  if (poly.size() >= 3 && PolygonContains(poly, p)) {
    if (on) *on = p;
    return 0.0;
  }
  Eigen::Vector2d a, b;
  const double d = decompose::ConvexDistance(poly, Polygon2{p}, &a, &b);
  if (on) *on = a;
  return d;
}

double LineAngle(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

}  // namespace

bool PlannerOptions::IsValid(std::string* why) const {
  auto bad = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(finger_radius_m > 0) || !(standoff_m > 0) || !(clearance_m >= 0))
    return bad("finger radius and standoff must be > 0, clearance >= 0");
  if (!(finger_friction > 0) || !(workspace_half_m > 0) || !(reach_m > 0))
    return bad("finger friction, workspace and reach must be > 0");
  if (directions < 4 || offsets < 3) return bad("directions >= 4 and offsets >= 3");
  return true;
}

Roundness MeasureRoundness(const Polygon2& fp) {
  Roundness out;
  if (fp.size() < 3) return out;
  const Eigen::Vector2d c = PolygonCentroid(fp);
  double r = 0;
  for (const auto& p : fp) r = std::max(r, (p - c).norm());
  const double area = std::abs(SignedArea(fp));
  if (r > 0) out.circle_fill = area / (M_PI * r * r);
  double min_rect = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < fp.size(); ++i) {
    const Eigen::Vector2d e = fp[(i + 1) % fp.size()] - fp[i];
    if (e.squaredNorm() == 0) continue;
    const Eigen::Vector2d u = e.normalized(), v(-u.y(), u.x());
    double lo_u = INFINITY, hi_u = -INFINITY, lo_v = INFINITY, hi_v = -INFINITY;
    for (const auto& p : fp) {
      lo_u = std::min(lo_u, u.dot(p)), hi_u = std::max(hi_u, u.dot(p));
      lo_v = std::min(lo_v, v.dot(p)), hi_v = std::max(hi_v, v.dot(p));
    }
    min_rect = std::min(min_rect, (hi_u - lo_u) * (hi_v - lo_v));
  }
  if (min_rect > 0 && std::isfinite(min_rect)) out.rect_fill = area / min_rect;
  return out;
}

bool IsRound(const Polygon2& fp) {
  // A disk fills the circle through its farthest point; a square fills 64% of
  // it, a voxel disk's hull about 95%. But one ghost cell the carving left
  // beside a cylinder moves that farthest point out: the hull of a real
  // cylinder often fills less than 85% of the circle.
  // So also its share of the smallest rectangle around it (one side on a
  // hull edge; footprints are hulls): a disk fills pi/4 = 79% of it, a box's
  // hull nearly all, and a ghost cell moves both little. Over the scans of
  // the 40 random scenes at 1x and 3x: cylinders 79-90% (with the circle, 4
  // of 122 missed, against 24 by the circle alone); boxes 72-100% (3 of 215,
  // odd-shaped nodes, under 85%).
  const Roundness r = MeasureRoundness(fp);
  return r.circle_fill > 0.85 || r.rect_fill < 0.85;
}

bool MayBeRound(const Polygon2& fp) {
  // Over the scans of 120 random scenes at 1x, IsRound missed 3 of 165
  // cylinder nodes: they filled 86-87% of their rectangle (81-84% of the
  // circle), as did a fourth (85%) under a finger with no grip; 2 of 328 box
  // nodes fall in that band.
  const Roundness r = MeasureRoundness(fp);
  return r.circle_fill > 0.80 || r.rect_fill < 0.875;
}

// How far a push's start is slid to see whether it nears a neighbour it
// stands against, and by how much nearer it may come (the footprints' own
// roughness).
constexpr double kStartSlideM = 0.002;
// A push on a node's far part meets it at least this share of the way from
// the earlier contact to the footprint's farthest corner, and goes at most 60
// degrees towards the part that held.
constexpr double kFarPartShare = 0.6;
constexpr double kTowardsHeldCos = 0.5;
constexpr double kNearerM = 0.0002;

Result<PushPlan> PlanPush(const model::Model& m, const std::string& id, const PushIntent& intent,
                          const PlannerOptions& o) {
  using R = Result<PushPlan>;
  std::string why;
  if (!o.IsValid(&why)) return R::Fail("push planner: " + why);
  const model::Node* node = m.FindNode(id);
  const model::Arc* support = m.SupportOf(id);
  if (!node || node->kind != model::NodeKind::kObject || !support)
    return R::Fail("push planner: no object \"" + id + "\" in the model");
  if (node->footprint.size() < 3) return R::Fail("push planner: \"" + id + "\" has no footprint");
  if (!intent.direction.allFinite() || !(intent.travel_m > 0))
    return R::Fail("push planner: the intent's direction must be finite and travel > 0");

  const Polygon2& fp = node->footprint;
  const Eigen::Vector2d c = PolygonCentroid(fp);
  const double base = support->contact_height.value_or(0.0);
  const double z = base + 0.5 * (node->top_height - base);
  // What the finger could hit at its height.
  std::vector<Obstacle> obstacles;
  for (const auto& a : m.arcs) {
    if (a.kind != model::ArcKind::kSupport || a.child == id) continue;
    const model::Node* n = m.FindNode(a.child);
    if (!n || n->footprint.size() < 3) continue;
    const double b = a.contact_height.value_or(0.0);
    if (z >= b - 0.001 && z <= n->top_height + 0.001)
      obstacles.push_back({n->id, n->footprint, decompose::ConvexDistance(fp, n->footprint)});
  }
  double reach = 0;
  for (const auto& p : fp) reach = std::max(reach, (p - c).norm());
  const double r = o.finger_radius_m;
  const double friction_angle = std::atan(o.finger_friction);

  struct Candidate {
    PushPlan plan;
    double score = -1;
  };
  Candidate best, best_any;
  double far_reach = 0;  // from `intent.far_from` to the footprint's farthest corner
  if (intent.far_from)
    for (const auto& p : fp) far_reach = std::max(far_reach, (p - *intent.far_from).norm());
  auto consider = [&](const Eigen::Vector2d& d, double offset, double direction_bonus) {
    const Eigen::Vector2d e(-d.y(), d.x());
    const Eigen::Vector2d origin = c + offset * e;
    auto gap = [&](double s) { return Distance(fp, origin + s * d) - r; };
    double s0 = -(reach + o.standoff_m + 2 * r);
    if (gap(s0) <= 0) return;
    // Ternary search for the closest approach, then bisection for first contact.
    double lo = s0, hi = reach;
    for (int i = 0; i < 32; ++i) {  // (2/3)^32 of 0.3 m: a micrometre
      const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
      if (gap(a) < gap(b)) {
        hi = b;
      } else {
        lo = a;
      }
    }
    double s_in = 0.5 * (lo + hi);
    if (gap(s_in) > -0.0005) return;  // grazes or misses
    double s_out = s0;
    for (int i = 0; i < 24; ++i) {  // 0.3 m / 2^24: below a micrometre
      const double mid = 0.5 * (s_out + s_in);
      (gap(mid) > 0 ? s_out : s_in) = mid;
    }
    const Eigen::Vector2d finger = origin + s_out * d;
    Eigen::Vector2d on;
    Distance(fp, finger, &on);
    Eigen::Vector2d n = finger - on;
    if (n.norm() < 1e-9) return;
    n.normalize();  // outward
    // The contact force lies in the friction cone about -n, nearest the push.
    const double alpha = std::acos(std::clamp(d.dot(-n), -1.0, 1.0));
    if (alpha > 1.2) return;  // too oblique: the finger would glance off
    Eigen::Vector2d f = d;
    if (alpha > friction_angle) {
      const double side = (-n).x() * d.y() - (-n).y() * d.x() > 0 ? 1.0 : -1.0;
      f = Eigen::Rotation2Dd(side * friction_angle) * (-n);
    }
    const Eigen::Vector2d lever = on - c;
    // On a node's far part (`far_from`): far from the earlier contact, and
    // not towards it, where the far part would jam against the part that
    // held (as random-592's free box did against its fixed twin).
    if (intent.far_from && ((on - *intent.far_from).norm() < kFarPartShare * far_reach ||
                            d.dot((*intent.far_from - on).normalized()) > kTowardsHeldCos))
      return;
    const double arm = std::abs(lever.x() * f.y() - lever.y() * f.x());
    // The finger's path from its start to the contact touches nothing else.
    const Eigen::Vector2d start = finger - o.standoff_m * d;
    if (std::abs(start.x()) > o.workspace_half_m || std::abs(start.y()) > o.workspace_half_m)
      return;
    if (Eigen::Vector3d(start.x(), start.y(), z).norm() > o.reach_m) return;
    for (const auto& ob : obstacles)
      for (double s = 0; s <= o.standoff_m + 1e-9; s += 0.002)
        if (Distance(ob.footprint, start + s * d) <= r + o.clearance_m) return;
    // The object, moved by the push, stays in its free space and off its
    // neighbours on the way there too: the hull it sweeps (a thin neighbour
    // 5 mm ahead is clear of it after 55 mm, and in the way before that).
    bool keeps = true;
    const Eigen::Vector2d shift = (intent.travel_m + 0.005) * d;
    Polygon2 moved = fp;
    for (auto& p : moved) p += shift;
    if (support->free_space && support->free_space->size() >= 3)
      for (const auto& p : moved) keeps = keeps && PolygonContains(*support->free_space, p);
    Polygon2 swept = fp;
    swept.insert(swept.end(), moved.begin(), moved.end());
    swept = decompose::ConvexHull(std::move(swept));
    // One it already stands against must not come nearer as it starts (or,
    // touching it, go into it: clear of it a little back, not a little on).
    // The distance between convex shapes, one sliding, is convex in the
    // slide, so it comes no nearer later either; one it slides along stays
    // touching both ways, and only the end is checked.
    Polygon2 ahead = fp, back = fp;
    for (auto& p : ahead) p += kStartSlideM * d;
    for (auto& p : back) p -= kStartSlideM * d;
    for (const auto& ob : obstacles) {
      const double now = ob.apart_m;
      bool nearing = false;
      if (now > o.clearance_m) {
        nearing = decompose::ConvexDistance(swept, ob.footprint) <= o.clearance_m;
      } else if (now > 0) {
        nearing = decompose::ConvexDistance(ahead, ob.footprint) < now - kNearerM;
      } else {
        nearing = decompose::ConvexDistance(ahead, ob.footprint) <= 0 &&
                  decompose::ConvexDistance(back, ob.footprint) > 0;
      }
      keeps = keeps && !nearing && decompose::ConvexDistance(moved, ob.footprint) > o.clearance_m;
    }
    PushPlan plan;
    plan.start = {start.x(), start.y(), z};
    plan.direction = d;
    plan.travel_m = intent.travel_m;
    plan.contact = on;
    plan.moment_arm_m = arm;
    plan.keeps_free_space = keeps;
    // Prefer the larger arm; among near-equal arms, a contact nearer the
    // middle of a face (it does not slip off a corner) and the asked-for bonus.
    const double score = intent.kind == PushIntent::Kind::kThroughCentroid
                             ? 1.0 - arm  // as little turning as the contact allows
                             : arm + 0.2 * direction_bonus * reach - 0.05 * std::abs(offset);
    if (score > best_any.score) best_any = {plan, score};
    if (keeps && score > best.score) best = {plan, score};
  };

  if (intent.kind == PushIntent::Kind::kThroughCentroid) {
    const Eigen::Vector2d d = intent.direction.normalized();
    for (double off : {0.0, 0.004, -0.004, 0.008, -0.008}) consider(d, off, 0.0);
  } else {
    std::vector<Eigen::Vector2d> dirs;
    for (int k = 0; k < o.directions; ++k) {
      const double a = 2 * M_PI * k / o.directions;
      dirs.emplace_back(std::cos(a), std::sin(a));
    }
    for (std::size_t i = 0; i < fp.size(); ++i) {  // every face's inward normal
      const Eigen::Vector2d edge = fp[(i + 1) % fp.size()] - fp[i];
      if (edge.norm() > 0.01)
        dirs.push_back(Eigen::Vector2d(edge.y(), -edge.x()).normalized() * -1);
    }
    for (const auto& d : dirs) {
      double bonus = 0;
      if (intent.kind == PushIntent::Kind::kNewDirection) {
        double nearest = M_PI / 2;
        for (const auto& a : intent.avoid) nearest = std::min(nearest, LineAngle(a, d));
        if (nearest < o.min_direction_change_rad) continue;
        bonus = nearest / (M_PI / 2);
      }
      const Eigen::Vector2d e(-d.y(), d.x());
      double wlo = std::numeric_limits<double>::infinity(), whi = -wlo;
      for (const auto& p : fp) {
        wlo = std::min(wlo, e.dot(p - c));
        whi = std::max(whi, e.dot(p - c));
      }
      const double margin = std::max(0.006, 0.15 * (whi - wlo));
      for (int k = 0; k < o.offsets; ++k) {
        const double off = wlo + margin + (whi - wlo - 2 * margin) * k / (o.offsets - 1);
        if (off > whi - margin + 1e-12) break;
        consider(d, off, bonus);
      }
    }
  }
  if (best.score >= 0) return R::Ok(best.plan);
  // Nothing keeps it clear of its neighbours over this travel: a shorter push might.
  if (intent.travel_m > 0.015) {
    PushIntent shorter = intent;
    shorter.travel_m = 0.5 * intent.travel_m;
    auto again = PlanPush(m, id, shorter, o);
    if (again.ok() && again.value->keeps_free_space) return again;
  }
  if (best_any.score >= 0) return R::Ok(best_any.plan);
  return R::Fail("push planner: no reachable contact on \"" + id +
                 "\" whose approach is clear of the other objects");
}

}  // namespace hv::learn
