#include "solver/core/footprint.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/core/check.h"

namespace hv {
namespace {

Eigen::Matrix2d Rotation(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

// Point in the rectangle's own frame.
Eigen::Vector2d ToLocal(const Footprint& rect, const Eigen::Vector2d& p) {
  return Rotation(rect.yaw).transpose() * (p - rect.center);
}

// Signed distance from a point to a rectangle (negative inside).
double PointRectangleSignedDistance(const Footprint& rect, const Eigen::Vector2d& p) {
  const Eigen::Vector2d q = ToLocal(rect, p).cwiseAbs() - rect.half_extents;
  const Eigen::Vector2d outside = q.cwiseMax(0.0);
  return outside.norm() + std::min(std::max(q.x(), q.y()), 0.0);
}

double RectangleRectangle(const Footprint& a, const Footprint& b) {
  const Polygon2 pa = a.Outline(), pb = b.Outline();
  // Separating axis theorem over the four face normals gives the exact
  // penetration depth of two convex polygons.
  double max_gap = -std::numeric_limits<double>::infinity();
  for (const Footprint* f : {&a, &b}) {
    const Eigen::Matrix2d r = Rotation(f->yaw);
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Vector2d n = r.col(axis);
      double min_a = INFINITY, max_a = -INFINITY, min_b = INFINITY, max_b = -INFINITY;
      for (const auto& p : pa) {
        min_a = std::min(min_a, n.dot(p));
        max_a = std::max(max_a, n.dot(p));
      }
      for (const auto& p : pb) {
        min_b = std::min(min_b, n.dot(p));
        max_b = std::max(max_b, n.dot(p));
      }
      max_gap = std::max(max_gap, std::max(min_b - max_a, min_a - max_b));
    }
  }
  if (max_gap <= 0.0) return max_gap;
  // Separated: the distance between two disjoint convex polygons is attained
  // between a vertex of one and an edge of the other.
  double best = INFINITY;
  for (int k = 0; k < 2; ++k) {
    const Polygon2& verts = k == 0 ? pa : pb;
    const Polygon2& edges = k == 0 ? pb : pa;
    for (const auto& v : verts) {
      for (std::size_t i = 0; i < edges.size(); ++i) {
        best = std::min(best,
                        (ClosestOnSegment(v, edges[i], edges[(i + 1) % edges.size()]) - v).norm());
      }
    }
  }
  return best;
}

}  // namespace

Footprint Footprint::Rectangle(const Eigen::Vector2d& center, double yaw,
                               const Eigen::Vector2d& half_extents) {
  HV_THROW_UNLESS(half_extents.x() > 0.0 && half_extents.y() > 0.0,
                  "rectangle half extents must be positive, got " << half_extents.transpose());
  Footprint f;
  f.kind = Kind::kRectangle;
  f.center = center;
  f.yaw = yaw;
  f.half_extents = half_extents;
  return f;
}

Footprint Footprint::Disk(const Eigen::Vector2d& center, double radius) {
  HV_THROW_UNLESS(radius > 0.0, "disk radius must be positive, got " << radius);
  Footprint f;
  f.kind = Kind::kDisk;
  f.center = center;
  f.radius = radius;
  return f;
}

double Footprint::Area() const {
  return kind == Kind::kDisk ? M_PI * radius * radius : 4.0 * half_extents.x() * half_extents.y();
}

bool Footprint::Contains(const Eigen::Vector2d& p, double tolerance) const {
  if (kind == Kind::kDisk) return (p - center).norm() <= radius + tolerance;
  return PointRectangleSignedDistance(*this, p) <= tolerance;
}

Polygon2 Footprint::Outline(int disk_segments) const {
  Polygon2 out;
  if (kind == Kind::kDisk) {
    HV_THROW_UNLESS(disk_segments >= 3, "a disk outline needs at least 3 segments");
    for (int i = 0; i < disk_segments; ++i) {
      const double a = 2.0 * M_PI * i / disk_segments;
      out.emplace_back(center + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    return out;
  }
  const Eigen::Matrix2d r = Rotation(yaw);
  const double hx = half_extents.x(), hy = half_extents.y();
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(hx, hy), Eigen::Vector2d(-hx, hy),
                                        Eigen::Vector2d(-hx, -hy), Eigen::Vector2d(hx, -hy)}) {
    out.emplace_back(center + r * corner);
  }
  return out;
}

double SignedSeparation(const Footprint& a, const Footprint& b) {
  using Kind = Footprint::Kind;
  if (a.kind == Kind::kDisk && b.kind == Kind::kDisk) {
    return (a.center - b.center).norm() - a.radius - b.radius;
  }
  if (a.kind == Kind::kDisk) return PointRectangleSignedDistance(b, a.center) - a.radius;
  if (b.kind == Kind::kDisk) return PointRectangleSignedDistance(a, b.center) - b.radius;
  return RectangleRectangle(a, b);
}

double SignedArea(const Polygon2& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& p = polygon[i];
    const auto& q = polygon[(i + 1) % polygon.size()];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * twice;
}

Eigen::Vector2d PolygonCentroid(const Polygon2& p) {
  double a = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % p.size()];
    const double w = u.x() * v.y() - v.x() * u.y();
    a += w;
    c += w * (u + v);
  }
  if (std::abs(a) < 1e-15) {
    c.setZero();
    for (const auto& q : p) c += q;
    return c / static_cast<double>(std::max<std::size_t>(1, p.size()));
  }
  return c / (3 * a);
}

Polygon2 GridPointsInside(const Polygon2& polygon, int grid) {
  Polygon2 inside;
  if (polygon.size() < 3 || grid < 1) return inside;
  Eigen::Vector2d lo = polygon.front(), hi = polygon.front();
  for (const auto& v : polygon) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  for (int gx = 0; gx < grid; ++gx)
    for (int gy = 0; gy < grid; ++gy) {
      const Eigen::Vector2d x(lo.x() + (hi.x() - lo.x()) * (gx + 0.5) / grid,
                              lo.y() + (hi.y() - lo.y()) * (gy + 0.5) / grid);
      if (PolygonContains(polygon, x)) inside.push_back(x);
    }
  return inside;
}

double MeanDistanceFromCentroid(const Polygon2& polygon) {
  if (polygon.size() < 3 || std::abs(SignedArea(polygon)) <= 0) return 0.0;
  const Eigen::Vector2d c = PolygonCentroid(polygon);
  const Polygon2 samples = GridPointsInside(polygon, 64);
  double sum = 0.0;
  for (const auto& x : samples) sum += (x - c).norm();
  return samples.empty() ? 0.0 : sum / samples.size();
}

bool PolygonContains(const Polygon2& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const auto& a = polygon[i];
    const auto& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

Eigen::Vector2d ClosestOnSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                 const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

double DistanceToOutline(const Polygon2& polygon, const Eigen::Vector2d& p) {
  double best = INFINITY;
  for (std::size_t i = 0; i < polygon.size(); ++i)
    best = std::min(
        best, (ClosestOnSegment(p, polygon[i], polygon[(i + 1) % polygon.size()]) - p).norm());
  return best;
}

double DistanceToPolygon(const Polygon2& polygon, const Eigen::Vector2d& p) {
  return PolygonContains(polygon, p) ? 0.0 : DistanceToOutline(polygon, p);
}

}  // namespace hv
