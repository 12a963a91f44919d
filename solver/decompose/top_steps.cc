#include "solver/decompose/top_steps.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace hv::decompose {
namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// 1.4826 x the median absolute deviation: a standard deviation that a few
// stray returns (a mark's rim, an edge pixel) do not inflate.
double RobustSigma(const std::vector<double>& v) {
  const double m = Median(v);
  std::vector<double> dev;
  dev.reserve(v.size());
  for (double x : v) dev.push_back(std::abs(x - m));
  return 1.4826 * Median(dev);
}

// Each return's height as the median of the returns within `radius` of it
// (in xy, itself included). At 3x the range noise, 0.9 mm, is more than the
// quarter of a 3 mm step that a level's spread may be (random-146 at 3x:
// boxes 37.0 and 40.1 mm tall, flush, stayed one part). A median keeps a
// straight step edge sharp, and a slope a slope. The levels are found and
// judged on these heights; the line is drawn through the returns' own.
std::vector<double> MedianHeights(const std::vector<Eigen::Vector2d>& xy,
                                  const std::vector<double>& z, double radius) {
  const int n = static_cast<int>(xy.size());
  if (n == 0 || !(radius > 0)) return z;
  Eigen::Vector2d lo = xy[0];
  for (const auto& q : xy) lo = lo.cwiseMin(q);
  auto cell_of = [&](const Eigen::Vector2d& q) {
    return Eigen::Vector2i(static_cast<int>(std::floor((q.x() - lo.x()) / radius)),
                           static_cast<int>(std::floor((q.y() - lo.y()) / radius)));
  };
  std::map<std::pair<int, int>, std::vector<int>> cells;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2i c = cell_of(xy[k]);
    cells[{c.x(), c.y()}].push_back(k);
  }
  std::vector<double> out(n), near;
  for (int k = 0; k < n; ++k) {
    near.clear();
    const Eigen::Vector2i c = cell_of(xy[k]);
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj) {
        const auto it = cells.find({c.x() + di, c.y() + dj});
        if (it == cells.end()) continue;
        for (int m : it->second)
          if ((xy[m] - xy[k]).squaredNorm() <= radius * radius) near.push_back(z[m]);
      }
    out[k] = Median(near);
  }
  return out;
}

struct Line {
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // towards the higher level
  double offset = 0;
  int misplaced = 0;
};

// The line at normal angle `a` that leaves fewest returns on the wrong side
// (the higher level on the normal's side).
Line BestLineAt(const std::vector<Eigen::Vector2d>& xy, const std::vector<char>& high, double a) {
  const int n = static_cast<int>(xy.size());
  const Eigen::Vector2d normal(std::cos(a), std::sin(a));
  std::vector<double> s(n);
  for (int k = 0; k < n; ++k) s[k] = normal.dot(xy[k]);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int x, int y) { return s[x] < s[y]; });
  // The line below every return: every low return is on the wrong side.
  int wrong = n - static_cast<int>(std::count(high.begin(), high.end(), 1));
  Line best{normal, s[order[0]] - 1e-9, wrong};
  for (int r = 0; r + 1 < n; ++r) {
    wrong += high[order[r]] ? 1 : -1;  // return r now lies below the line
    if (wrong < best.misplaced) best = {normal, 0.5 * (s[order[r]] + s[order[r + 1]]), wrong};
  }
  return best;
}

// The step line: the fewest returns on the wrong side, searched by degrees,
// then by tenths within 3 degrees. Many directions leave none on the wrong
// side (the returns lie a pixel apart); the middle of those is taken.
Line BestLine(const std::vector<Eigen::Vector2d>& xy, const std::vector<char>& high) {
  Line coarse;
  coarse.misplaced = static_cast<int>(xy.size()) + 1;
  double a0 = 0;
  for (int d = 0; d < 360; ++d) {
    const Line l = BestLineAt(xy, high, d * M_PI / 180);
    if (l.misplaced < coarse.misplaced) coarse = l, a0 = d * M_PI / 180;
  }
  std::vector<std::pair<double, Line>> fine;
  int fewest = coarse.misplaced;
  for (int t = -30; t <= 30; ++t) {
    const double a = a0 + t * M_PI / 1800;
    fine.emplace_back(a, BestLineAt(xy, high, a));
    fewest = std::min(fewest, fine.back().second.misplaced);
  }
  std::vector<double> best_angles;
  for (const auto& [a, l] : fine)
    if (l.misplaced == fewest) best_angles.push_back(a);
  return BestLineAt(xy, high, best_angles[best_angles.size() / 2]);
}

Part HalfOf(const Part& whole, const Eigen::Vector2d& normal, double offset, double top_m,
            double voxel_m) {
  Part p = whole;
  p.footprint = ClipToHalfPlane(whole.footprint, normal, offset);
  p.contact = ClipToHalfPlane(whole.contact, normal, offset);
  // The top slice of the whole may hold only the higher level (the lower one
  // is a voxel or two down): each half's top is its footprint.
  p.top = p.footprint;
  p.top_height = top_m;
  const double area = std::abs(SignedArea(p.footprint));
  p.volume = area * std::max(0.0, top_m - whole.base_height);
  p.voxels = static_cast<int>(std::lround(p.volume / (voxel_m * voxel_m * voxel_m)));
  const Eigen::Vector2d c = PolygonCentroid(p.footprint);
  p.centroid = Eigen::Vector3d(c.x(), c.y(), 0.5 * (whole.base_height + top_m));
  Eigen::Vector2d lo = p.footprint.front(), hi = p.footprint.front();
  for (const auto& q : p.footprint) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  p.bbox_min = Eigen::Vector3d(lo.x(), lo.y(), whole.base_height);
  p.bbox_max = Eigen::Vector3d(hi.x(), hi.y(), top_m);
  return p;
}

}  // namespace

bool TopStepOptions::IsValid(std::string* why) const {
  auto bad = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(min_step_m > 0)) return bad("top step min_step_m must be > 0");
  if (!(window_below_voxels > 0) || !(window_above_voxels >= 0))
    return bad("top step window_below_voxels must be > 0 and window_above_voxels >= 0");
  if (!(edge_margin_voxels >= 0)) return bad("top step edge_margin_voxels must be >= 0");
  if (!(median_radius_voxels >= 0)) return bad("top step median_radius_voxels must be >= 0");
  if (min_points < 3) return bad("top step min_points must be >= 3");
  if (!(min_share > 0 && min_share < 0.5)) return bad("top step min_share must be in (0, 0.5)");
  if (!(max_misplaced_share >= 0 && max_misplaced_share < 0.5))
    return bad("top step max_misplaced_share must be in [0, 0.5)");
  return true;
}

std::vector<TopStep> SplitFlushSteps(const std::vector<Eigen::Vector3d>& top_points, double voxel_m,
                                     const Eigen::Vector2d& workspace_m, double adjacency_gap_m,
                                     const TopStepOptions& o, Decomposition* d) {
  std::vector<TopStep> steps;
  std::vector<Part>& parts = d->parts;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Part whole = parts[i];
    if (whole.footprint.size() < 3) continue;
    // The returns on this part's top, clear of its outline (the footprint's:
    // the top slice may hold only the higher level).
    std::vector<Eigen::Vector2d> xy;
    std::vector<double> z;
    for (const Eigen::Vector3d& q : top_points) {
      if (q.z() < whole.top_height - o.window_below_voxels * voxel_m ||
          q.z() > whole.top_height + o.window_above_voxels * voxel_m)
        continue;
      if (!PolygonContains(whole.footprint, q.head<2>()) ||
          DistanceToOutline(whole.footprint, q.head<2>()) < o.edge_margin_voxels * voxel_m)
        continue;
      // Nor those on the top of a neighbour (on the same carrier) that the
      // outline reaches over: a neighbour already found is no level of this
      // one (random-109 at 3x: a box's hull took in its flush, taller
      // neighbour's top). A part it carries may be a level of it: a ragged
      // top can start one (random-161).
      const auto on_other = [&](const Part& other) {
        return &other != &parts[i] && other.parent == whole.parent &&
               std::abs(q.z() - other.top_height) < voxel_m &&
               PolygonContains(other.footprint, q.head<2>());
      };
      if (std::any_of(parts.begin(), parts.end(), on_other)) continue;
      xy.push_back(q.head<2>());
      z.push_back(q.z());
    }
    const int n = static_cast<int>(z.size());
    if (n < 2 * o.min_points) continue;
    const std::vector<double> raw_z = z;
    z = MedianHeights(xy, z, o.median_radius_voxels * voxel_m);
    // Two levels by 2-means on the heights.
    double lo = *std::min_element(z.begin(), z.end()), hi = *std::max_element(z.begin(), z.end());
    std::vector<char> high(n, 0);
    for (int it = 0; it < 30; ++it) {
      const double cut = 0.5 * (lo + hi);
      double sl = 0, sh = 0;
      int nl = 0, nh = 0;
      for (int k = 0; k < n; ++k) {
        high[k] = z[k] > cut;
        (high[k] ? sh : sl) += z[k];
        (high[k] ? nh : nl) += 1;
      }
      if (nl == 0 || nh == 0) break;
      lo = sl / nl, hi = sh / nh;
    }
    std::vector<double> z_high, z_low;
    for (int k = 0; k < n; ++k) (high[k] ? z_high : z_low).push_back(z[k]);
    const int min_each = std::max(o.min_points, static_cast<int>(std::ceil(o.min_share * n)));
    if (static_cast<int>(z_high.size()) < min_each || static_cast<int>(z_low.size()) < min_each)
      continue;
    const double high_m = Median(z_high), low_m = Median(z_low);
    const double gap = high_m - low_m;
    // Two flat levels: a gap well over each level's own spread (a slope or
    // noise split in two has levels as wide as the gap between them).
    if (gap < o.min_step_m || RobustSigma(z_high) > 0.25 * gap || RobustSigma(z_low) > 0.25 * gap)
      continue;
    // On either side of one straight line (flush faces are planes).
    // (Drawn through median heights, a step along the returns' grid rows
    // came out a degree off: the grid, not the noise, then decides.)
    std::vector<char> raw_high(n);
    for (int k = 0; k < n; ++k) raw_high[k] = raw_z[k] > 0.5 * (high_m + low_m);
    const Line line = BestLine(xy, raw_high);
    if (line.misplaced > o.max_misplaced_share * n) continue;
    Part up = HalfOf(whole, -line.normal, -line.offset, high_m, voxel_m);
    Part down = HalfOf(whole, line.normal, line.offset, low_m, voxel_m);
    if (up.footprint.size() < 3 || down.footprint.size() < 3 || up.top.size() < 3 ||
        down.top.size() < 3)
      continue;
    // Renumber: the lower half goes right after the higher one, so carriers
    // still come before what they carry; a child goes with the half under it.
    const int at = static_cast<int>(i);
    for (Part& p : parts)
      if (p.parent > at) ++p.parent;
    for (Part& p : parts) {
      if (p.parent != at) continue;
      const Eigen::Vector2d c = p.contact.size() >= 3 ? PolygonCentroid(p.contact)
                                                      : Eigen::Vector2d(p.centroid.head<2>());
      if (line.normal.dot(c) < line.offset) p.parent = at + 1;
    }
    parts[i] = up;
    parts.insert(parts.begin() + at + 1, down);
    steps.push_back({at, line.normal, line.offset, high_m, low_m, n, line.misplaced});
    ++i;  // the lower half is not looked at again
  }
  if (!steps.empty()) RelateParts(workspace_m, adjacency_gap_m, d);
  return steps;
}

}  // namespace hv::decompose
