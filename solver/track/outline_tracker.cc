#include "solver/track/outline_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "solver/motion/rigid_fit.h"

namespace hv::track {
namespace {

using Points = std::vector<Eigen::Vector2d>;

struct IcpResult {
  model::Motion2 motion;
  double score = std::numeric_limits<double>::infinity();  // truncated squared distances
  double rms = 0;
  int inliers = 0;
};

// Point-to-point ICP from `start`, trimmed at `cutoff`: pairs farther apart
// are left out of the fit, and count `cutoff`^2 in the score.
IcpResult Icp(const Points& src, const Points& dst, model::Motion2 m, bool rotate, double cutoff,
              int iterations) {
  IcpResult r;
  std::vector<int> nearest(src.size());
  std::vector<double> d2(src.size());
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < src.size(); ++i) {
      const Eigen::Vector2d q = motion::Apply(m, src[i]);
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < dst.size(); ++j) {
        const double dd = (dst[j] - q).squaredNorm();
        if (dd < best) best = dd, nearest[i] = static_cast<int>(j);
      }
      d2[i] = best;
    }
    // Trim at three times the median distance (at least the cutoff's half).
    std::vector<double> sorted = d2;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double keep2 = std::min(
        cutoff * cutoff, std::max(9.0 * sorted[sorted.size() / 2], 0.25 * cutoff * cutoff));
    Eigen::Vector2d cs = Eigen::Vector2d::Zero(), cd = Eigen::Vector2d::Zero();
    int n = 0;
    for (std::size_t i = 0; i < src.size(); ++i) {
      if (d2[i] > keep2) continue;
      cs += src[i];
      cd += dst[nearest[i]];
      ++n;
    }
    if (n < 3) break;
    cs /= n;
    cd /= n;
    model::Motion2 next;
    if (rotate) {
      double sxx = 0, sxy = 0;  // sum of dot and cross products about the centroids
      for (std::size_t i = 0; i < src.size(); ++i) {
        if (d2[i] > keep2) continue;
        const Eigen::Vector2d a = src[i] - cs, b = dst[nearest[i]] - cd;
        sxx += a.dot(b);
        sxy += a.x() * b.y() - a.y() * b.x();
      }
      next.theta = std::atan2(sxy, sxx);
    }
    next.t = cd - Eigen::Rotation2Dd(next.theta) * cs;
    const bool settled = (next.t - m.t).norm() < 1e-6 && std::abs(next.theta - m.theta) < 1e-6;
    m = next;
    if (settled) break;
  }
  r.motion = m;
  r.score = 0;
  double sum2 = 0;
  for (const auto& p : src) {
    const Eigen::Vector2d q = motion::Apply(m, p);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& d : dst) best = std::min(best, (d - q).squaredNorm());
    r.score += std::min(best, cutoff * cutoff);
    if (best < cutoff * cutoff) sum2 += best, ++r.inliers;
  }
  r.rms = r.inliers > 0 ? std::sqrt(sum2 / r.inliers) : std::numeric_limits<double>::infinity();
  return r;
}

// A view whose optical axis is more than about 18 degrees off the vertical.
bool FromTheSide(const RangeImage& image) {
  return image.world_T_sensor.linear().col(2).z() > -0.95;
}

// The mean of the points in each square cell of side `cell_m`.
Points ThinToCells(const Points& pts, double cell_m) {
  std::map<std::pair<long, long>, std::pair<Eigen::Vector2d, int>> cells;
  for (const auto& p : pts) {
    const std::pair<long, long> key{std::lround(std::floor(p.x() / cell_m)),
                                    std::lround(std::floor(p.y() / cell_m))};
    auto& c = cells.try_emplace(key, Eigen::Vector2d::Zero(), 0).first->second;
    c.first += p;
    ++c.second;
  }
  Points out;
  out.reserve(cells.size());
  for (const auto& [key, c] : cells) out.push_back(c.first / c.second);
  return out;
}

Eigen::Vector2d Mean(const Points& p) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& q : p) c += q;
  return p.empty() ? c : c / static_cast<double>(p.size());
}

// Of `pts`, those not on a neighbour's footprint: what stands there is the
// neighbour's (its sides stand in this body's height band too).
Points NotOnNeighbours(const Points& pts, const std::vector<Polygon2>& neighbours,
                       const OutlineOptions& o) {
  Points out;
  for (const auto& p : pts) {
    bool theirs = false;
    for (const auto& n : neighbours)
      theirs = theirs || DistanceToPolygon(n, p) <= o.neighbour_margin_m;
    if (!theirs) out.push_back(p);
  }
  return out;
}

// Points along the polygon's edges, about `step_m` apart.
Points AlongEdges(const Polygon2& poly, double step_m) {
  Points out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step_m)));
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return out;
}

// Fits the outline points `src` (where the body was) to `dst` (where it is
// now): trimmed ICP from several starts, the least turn among the best fits,
// and the marks' say where the best one misses them. `extra_shifts`: more
// starting shifts besides none and that of the points' means.
Result<OutlineMotion> FitOutline(
    const Points& src, const Points& dst, const std::vector<Eigen::Vector2d>& extra_shifts,
    const Polygon2& footprint, bool round, const OutlineOptions& o,
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& marks,
    const std::vector<model::Motion2>& starts, const char* src_points = "pixels") {
  using R = Result<OutlineMotion>;
  if (static_cast<int>(src.size()) < o.min_points || static_cast<int>(dst.size()) < o.min_points)
    return R::Fail("its outline showed " + std::to_string(std::min(src.size(), dst.size())) +
                   " range pixels (needs " + std::to_string(o.min_points) + ")");
  const double cutoff = 0.003;
  // Starting points: no motion, and the shift of the outlines' means (and,
  // from several views, of each view's: the sides one view sees fit a slide
  // along them as well, and they may outnumber the other's points that tell
  // it, random-3 under occluded marks); for a body that can turn, each at
  // angles 15 degrees apart over a half turn.
  std::vector<IcpResult> fits;
  std::vector<Eigen::Vector2d> shifts{Eigen::Vector2d::Zero(), Mean(dst) - Mean(src)};
  shifts.insert(shifts.end(), extra_shifts.begin(), extra_shifts.end());
  for (const Eigen::Vector2d& t0 : shifts) {
    for (int k = round ? 0 : -6; k <= (round ? 0 : 6); ++k) {
      model::Motion2 start;
      start.theta = k * M_PI / 12;
      const Eigen::Vector2d c = Mean(src);
      start.t = c + t0 - Eigen::Rotation2Dd(start.theta) * c;  // turn about the outline's mean
      fits.push_back(Icp(src, dst, start, !round, cutoff, o.icp_iterations));
    }
  }
  for (model::Motion2 start : starts) {
    if (round) {  // a round body's turn is not fitted: where its centre went
      const Eigen::Vector2d c = PolygonCentroid(footprint);
      start.t = motion::Apply(start, c) - c;
      start.theta = 0;
    }
    fits.push_back(Icp(src, dst, start, !round, cutoff, o.icp_iterations));
  }
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : fits) best = std::min(best, f.score);
  // A symmetric outline fits as well turned by a quarter or a half turn: of
  // the fits as good as the best, the one that turned least.
  const IcpResult* chosen = nullptr;
  for (const auto& f : fits) {
    if (f.score > 1.1 * best + 1e-12) continue;
    if (!chosen || std::abs(motion::WrapAngle(f.motion.theta)) <
                       std::abs(motion::WrapAngle(chosen->motion.theta)))
      chosen = &f;
  }
  // The marks seen choose among the fits that explain the outline, where the
  // one chosen misses them.
  auto mark_miss = [&](const IcpResult& f) {
    double worst = 0;
    for (const auto& [b, a] : marks)
      worst = std::max(worst, (motion::Apply(f.motion, b) - a).norm());
    return worst;
  };
  if (!marks.empty() && mark_miss(*chosen) > o.mark_agree_m) {
    const IcpResult* agrees = nullptr;
    const double least_inliers =
        std::max<double>(o.min_points, o.mark_fit_inlier_share * chosen->inliers);
    for (const auto& f : fits)
      if (f.inliers >= least_inliers && f.rms <= o.max_rms_m && mark_miss(f) <= o.mark_agree_m &&
          (!agrees || f.score < agrees->score))
        agrees = &f;
    if (agrees) chosen = agrees;
  }
  if (chosen->inliers < o.min_points || chosen->rms > o.max_rms_m)
    return R::Fail("its outline did not fit after the push (" + std::to_string(chosen->inliers) +
                   " of " + std::to_string(src.size()) + " " + src_points + " within 3 mm)");
  OutlineMotion out;
  out.motion = chosen->motion;
  out.motion.theta = motion::WrapAngle(out.motion.theta);
  out.rms_m = chosen->rms;
  out.points = static_cast<int>(src.size());
  out.inliers = chosen->inliers;
  // Pixel quantisation along a straight edge is correlated: about one pixel
  // in eight is an independent look.
  out.sigma_m =
      std::max(o.min_sigma_m, chosen->rms * std::sqrt(8.0 / std::max(8, chosen->inliers)));
  out.angle_known = !round;
  if (!marks.empty()) out.mark_miss_m = mark_miss(*chosen);
  return R::Ok(out);
}

}  // namespace

std::vector<Eigen::Vector2d> OutlinePoints(const RangeImage& image, const Polygon2& region,
                                           double margin_m, double base_height_m,
                                           double top_height_m, const OutlineOptions& o) {
  Points out;
  const int w = image.intrinsics.width, h = image.intrinsics.height;
  if (region.size() < 3 || image.depth_m.size() != static_cast<std::size_t>(w) * h) return out;
  auto z_at = [&](int u, int v) {
    return image.HasReturn(u, v) ? image.WorldPoint(u, v).z()
                                 : std::numeric_limits<double>::quiet_NaN();
  };
  // From the side, the foot of what stands on the top (overhanging it) also
  // drops to the floor beyond it: only the sides count there.
  const bool top_edges = !FromTheSide(image);
  auto on_top = [&](double z) {
    return top_edges && std::abs(z - top_height_m) <= o.height_band_m;
  };
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      if (!image.HasReturn(u, v)) continue;
      const Eigen::Vector3d p = image.WorldPoint(u, v);
      const bool side =
          p.z() > base_height_m + o.height_band_m && p.z() < top_height_m - o.height_band_m;
      if (!(side || on_top(p.z())) || DistanceToPolygon(region, p.head<2>()) > margin_m) continue;
      if (side) {  // a vertical side: it lies on the outline
        out.push_back(p.head<2>());
        continue;
      }
      // The edge lies between this pixel and a lower neighbour: half a
      // pixel towards it, at the top's depth (without this, outlines sit
      // half a pixel inside the top, differently once the body turns).
      const double depth = image.At(u, v);
      for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const double z = z_at(u + du, v + dv);
        if (std::isnan(z) || z >= top_height_m - o.height_band_m) continue;
        const Eigen::Vector3d half(0.5 * du * depth / image.intrinsics.fx,
                                   0.5 * dv * depth / image.intrinsics.fy, 0.0);
        out.push_back(p.head<2>() + (image.world_T_sensor.linear() * half).head<2>());
      }
    }
  }
  return out;
}

Result<OutlineMotion> TrackOutline(
    const RangeImage& before, const RangeImage& after, const Polygon2& footprint,
    double base_height_m, double top_height_m, bool round, const OutlineOptions& o,
    const std::vector<Polygon2>& neighbours,
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& marks,
    const std::vector<model::Motion2>& starts) {
  return TrackOutline({OutlineView{&before, &after}}, footprint, base_height_m, top_height_m, round,
                      o, neighbours, marks, starts);
}

Result<OutlineMotion> TrackOutline(
    const std::vector<OutlineView>& views, const Polygon2& footprint, double base_height_m,
    double top_height_m, bool round, const OutlineOptions& o,
    const std::vector<Polygon2>& neighbours,
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& marks,
    const std::vector<model::Motion2>& starts) {
  Points src, dst;
  int side_points = 0;
  std::vector<Eigen::Vector2d> view_shifts;  // each view's shift of its outline's mean
  // After the push, anywhere the body may have gone; before it, seen from
  // the side, beyond the corners a flush neighbour's sides continue (random-3
  // under occluded marks).
  auto own = [&](const Points& pts) { return NotOnNeighbours(pts, neighbours, o); };
  for (const OutlineView& view : views) {
    if (!view.before || !view.after) continue;
    const bool from_side = FromTheSide(*view.before);
    Points before = OutlinePoints(*view.before, footprint, 0.004, base_height_m, top_height_m, o);
    if (from_side) before = own(before);
    Points after = own(
        OutlinePoints(*view.after, footprint, o.search_radius_m, base_height_m, top_height_m, o));
    if (from_side) {
      // A view from the side sees each vertical side as many rows of pixels
      // that fall on the same line in x, y: one point per cell of it.
      before = ThinToCells(before, o.side_cell_m);
      after = ThinToCells(after, o.side_cell_m);
      // A view from the side that lost most of the sides it saw (what rides
      // on the body moved over them, or the body turned them away) would
      // fit them to what else it sees: it is left out (random-30 at 3x: a
      // pinned box kept 37 of 201 side points after its child slid over
      // them, and the fit turned it 93 degrees).
      if (after.size() < o.side_kept_share * before.size()) continue;
      side_points += static_cast<int>(before.size());
    }
    if (!before.empty() && !after.empty()) view_shifts.push_back(Mean(after) - Mean(before));
    src.insert(src.end(), before.begin(), before.end());
    dst.insert(dst.end(), after.begin(), after.end());
  }
  std::vector<Eigen::Vector2d> shifts;
  if (view_shifts.size() > 1) shifts = view_shifts;
  auto r = FitOutline(src, dst, shifts, footprint, round, o, marks, starts);
  if (r.ok()) r.value->side_points = side_points;
  return r;
}

Result<OutlineMotion> LocateFootprint(
    const RangeImage& after, const Polygon2& footprint, double base_height_m, double top_height_m,
    bool round, const OutlineOptions& o, const std::vector<Polygon2>& neighbours,
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& marks,
    const std::vector<model::Motion2>& starts) {
  using R = Result<OutlineMotion>;
  if (FromTheSide(after)) return R::Fail("locating a footprint needs a range image from the top");
  if (footprint.size() < 3) return R::Fail("the body has no footprint to locate");
  const Points src = AlongEdges(footprint, o.footprint_step_m);
  // One point per cell, as the footprint's edges are sampled: the sides
  // facing the sensor show many pixels, and would pull the outline's mean
  // (where a fit starts) towards them.
  const Points dst = ThinToCells(NotOnNeighbours(OutlinePoints(after, footprint, o.search_radius_m,
                                                               base_height_m, top_height_m, o),
                                                 neighbours, o),
                                 o.footprint_step_m);
  OutlineOptions fit = o;
  fit.max_rms_m = o.footprint_max_rms_m;
  fit.icp_iterations = o.footprint_icp_iterations;
  auto r = FitOutline(src, dst, {}, footprint, round, fit, marks, starts, "footprint points");
  if (!r.ok()) return r;
  if (r.value->inliers < o.footprint_min_share * r.value->points)
    return R::Fail("its footprint fitted the top range image after the push only at " +
                   std::to_string(r.value->inliers) + " of its " + std::to_string(r.value->points) +
                   " points (needs " +
                   std::to_string(static_cast<int>(std::ceil(o.footprint_min_share * 100))) + "%)");
  r.value->sigma_m = std::hypot(r.value->sigma_m, o.footprint_sigma_m);
  return r;
}

}  // namespace hv::track
