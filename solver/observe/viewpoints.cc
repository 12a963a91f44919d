#include "solver/observe/viewpoints.h"

#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

namespace hv::observe {

bool ViewpointOptions::IsValid(std::string* why) const {
  auto bad = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(object_clearance_m > 0)) return bad("object_clearance_m must be > 0");
  if (!(standoff_margin_m >= 0)) return bad("standoff_margin_m must be >= 0");
  if (!(fov_rad > 0 && fov_rad < M_PI)) return bad("fov_rad must be in (0, pi)");
  if (min_object_points < 3) return bad("min_object_points must be >= 3");
  if (!(max_reach_m > min_sensor_height_m)) return bad("max_reach_m must be > min_sensor_height_m");
  return true;
}

// Derivation in our z-up frame (the paper's formulas in 3.1 mix the axes):
// let c be the centroid of the object points, e1 the principal axis of their
// xy spread (in the plane of symmetry S) and e2 = z x e1 (normal to S). The
// paper puts V_top at (0, 0, H) above c and the side views on the axes of this
// frame at half the height, z_height / 2. A side view must see the whole width
// across its line of sight from its stand-off d: w / 2 <= (d - depth / 2) tan(fov / 2),
// so d = depth / 2 + (w / 2) / tan(fov / 2) + margin, where depth is the extent
// along the line of sight and w the larger of the width across it and the
// height. Then
//   V_front = c + d_x e1,  V_rear = c - d_x e1   (looking along -e1, +e1)
//   V_left  = c + d_y e2,  V_right = c - d_y e2  (looking along -e2, +e2)
// with d_x from (depth, w) = (x_width, max(y_width, z_height)) and d_y from
// (y_width, max(x_width, z_height)), each at height max(z_height / 2, the arm's minimum).
Result<ViewpointPlan> PlanViewpoints(const RangeImage& top, const ViewpointOptions& o) {
  using R = Result<ViewpointPlan>;
  std::string why;
  if (!o.IsValid(&why)) return R::Fail("viewpoints: " + why);
  const auto& k = top.intrinsics;
  if (k.width <= 0 || k.height <= 0 ||
      top.depth_m.size() != static_cast<std::size_t>(k.width) * k.height) {
    return R::Fail("viewpoints: the top range image is empty or malformed");
  }
  std::vector<Eigen::Vector3d> pts;
  int returns = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      if (!top.HasReturn(u, v)) continue;
      ++returns;
      const Eigen::Vector3d p = top.WorldPoint(u, v);
      if (p.z() > o.object_clearance_m) pts.push_back(p);
    }
  }
  if (returns == 0) return R::Fail("viewpoints: the top range image has no valid pixel");
  if (static_cast<int>(pts.size()) < o.min_object_points) {
    return R::Fail("viewpoints: the top view sees no object above the floor (" +
                   std::to_string(pts.size()) + " returns higher than " +
                   std::to_string(o.object_clearance_m) + " m)");
  }
  SceneExtent e;
  e.object_points = static_cast<int>(pts.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  e.min = e.max = pts[0];
  for (const auto& p : pts) {
    mean += p.head<2>();
    e.min = e.min.cwiseMin(p);
    e.max = e.max.cwiseMax(p);
  }
  mean /= pts.size();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) cov += (p.head<2>() - mean) * (p.head<2>() - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d e1 = eig.eigenvectors().col(1);  // largest eigenvalue last
  const Eigen::Vector2d e2(-e1.y(), e1.x());
  double lo1 = INFINITY, hi1 = -INFINITY, lo2 = INFINITY, hi2 = -INFINITY;
  for (const auto& p : pts) {
    const Eigen::Vector2d q = p.head<2>() - mean;
    lo1 = std::min(lo1, q.dot(e1)), hi1 = std::max(hi1, q.dot(e1));
    lo2 = std::min(lo2, q.dot(e2)), hi2 = std::max(hi2, q.dot(e2));
  }
  e.centre = mean;
  e.symmetry_axis_rad = std::atan2(e1.y(), e1.x());
  e.width_along_m = hi1 - lo1;
  e.width_across_m = hi2 - lo2;
  e.height_m = e.max.z();

  const double t = std::tan(o.fov_rad / 2);
  // Stand-offs measured from the centre, covering the far side of the extent.
  const double half1 = std::max(hi1, -lo1), half2 = std::max(hi2, -lo2);
  const double d1 = half1 + 0.5 * std::max(2 * half2, e.height_m) / t + o.standoff_margin_m;
  const double d2 = half2 + 0.5 * std::max(2 * half1, e.height_m) / t + o.standoff_margin_m;
  const double z = std::max(e.height_m / 2, o.min_sensor_height_m);
  const Eigen::Vector3d target(mean.x(), mean.y(), e.height_m / 2);
  // The farthest stand-off along `dir` within the reach (less a millimetre):
  // the larger root of |mean + d dir|^2 + z^2 = reach^2.
  auto within_reach = [&](const Eigen::Vector2d& dir, double d) {
    const double r = o.max_reach_m - 0.001, b = mean.dot(dir);
    const double disc = b * b - (mean.squaredNorm() + z * z - r * r);
    return disc > 0 ? std::min(d, -b + std::sqrt(disc)) : d;
  };
  ViewpointPlan plan;
  plan.extent = e;
  const std::array<Eigen::Vector2d, 4> dirs{e1, -e1, e2, -e2};
  for (std::size_t i = 0; i < 4; ++i) {
    const double wanted = i < 2 ? d1 : d2;
    const double d = std::max(0.0, within_reach(dirs[i], wanted));
    plan.brought_in_m[i] = wanted - d;
    const Eigen::Vector2d p = mean + d * dirs[i];
    plan.sides[i] = LookAt({p.x(), p.y(), z}, target);
  }
  return R::Ok(plan);
}

std::optional<Eigen::Isometry3d> SideViewOf(const Standing& body,
                                            const std::vector<Standing>& others,
                                            const BodyViewOptions& o) {
  const Polygon2& f = body.footprint;
  if (f.size() < 3) return std::nullopt;
  const Eigen::Vector2d c = PolygonCentroid(f);
  std::vector<Eigen::Vector2d> dirs;
  if (f.size() <= 8) {
    for (const auto& v : f)
      if ((v - c).norm() > 1e-6) dirs.push_back((v - c).normalized());
  }
  if (dirs.empty())
    for (int k = 0; k < 8; ++k) dirs.emplace_back(std::cos(k * M_PI / 4), std::sin(k * M_PI / 4));
  const double mid = 0.5 * (body.base_m + body.top_m);
  const double run = o.distance_m * std::cos(o.elevation_rad);
  const double rise = std::tan(o.elevation_rad);
  // Points along the sides at half height, and the lines of sight from them.
  std::vector<Eigen::Vector2d> sides;
  for (std::size_t i = 0; i < f.size(); ++i)
    for (int k = 0; k < 4; ++k)
      sides.push_back(f[i] + (f[(i + 1) % f.size()] - f[i]) * (k + 0.5) / 4);
  std::optional<Eigen::Isometry3d> best;
  double best_cut = 2;
  for (const Eigen::Vector2d& a : dirs) {
    const Eigen::Vector3d eye(c.x() + run * a.x(), c.y() + run * a.y(),
                              mid + o.distance_m * std::sin(o.elevation_rad));
    if (eye.norm() > o.max_reach_m - 1e-3 || eye.z() < o.min_sensor_height_m) continue;
    int facing = 0, cut = 0;
    for (const auto& p : sides) {
      const Eigen::Vector2d to_eye = (eye.head<2>() - p).normalized();
      // Facing the sensor: just outside it towards the eye is outside the body.
      if (PolygonContains(f, p + 0.002 * to_eye)) continue;
      ++facing;
      bool hidden = false;
      for (double s = 0.002; s < run && !hidden; s += 0.004) {
        const Eigen::Vector2d q = p + s * to_eye;
        const double h = mid + s * rise;
        for (const auto& other : others)
          if (h >= other.base_m && h <= other.top_m && PolygonContains(other.footprint, q)) {
            hidden = true;
            break;
          }
      }
      cut += hidden;
    }
    const double share = facing > 0 ? static_cast<double>(cut) / facing : 1.0;
    if (share < best_cut) {
      best_cut = share;
      best = LookAt(eye, Eigen::Vector3d(c.x(), c.y(), mid));
    }
  }
  return best;
}

}  // namespace hv::observe
