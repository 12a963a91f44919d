#pragma once
// Footprints: the horizontal cross-sections of the shapes the project models
// (boxes turned about z and upright cylinders), with exact signed separation.
// Units metres and radians, world frame z up.

#include <vector>

#include <Eigen/Core>

namespace hv {

using Polygon2 = std::vector<Eigen::Vector2d>;

/// A rectangle (centre, yaw, half extents along its own axes) or a disk.
struct Footprint {
  enum class Kind { kRectangle, kDisk };

  static Footprint Rectangle(const Eigen::Vector2d& center, double yaw,
                             const Eigen::Vector2d& half_extents);
  static Footprint Disk(const Eigen::Vector2d& center, double radius);

  Kind kind = Kind::kRectangle;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double yaw = 0.0;                                        ///< rectangles only
  Eigen::Vector2d half_extents = Eigen::Vector2d::Zero();  ///< rectangles only
  double radius = 0.0;                                     ///< disks only

  /// Area in m^2.
  double Area() const;
  /// True when `p` lies inside or on the boundary (within `tolerance` metres).
  bool Contains(const Eigen::Vector2d& p, double tolerance = 0.0) const;
  /// Counter-clockwise outline; disks use `disk_segments` vertices.
  Polygon2 Outline(int disk_segments = 32) const;
};

/// Signed separation of two footprints in metres: the gap between them when
/// positive, minus the penetration depth (the shortest translation that
/// separates them) when they overlap, 0 when they touch.
/// Exact for disk-disk and disk-rectangle; for rectangle-rectangle the
/// penetration depth is exact (separating axis) and a positive gap is the exact
/// Euclidean distance between the two outlines.
double SignedSeparation(const Footprint& a, const Footprint& b);

/// Signed area of a polygon (positive when counter-clockwise), m^2.
double SignedArea(const Polygon2& polygon);

/// The area centroid of a polygon (the vertex mean for a degenerate one).
Eigen::Vector2d PolygonCentroid(const Polygon2& polygon);

/// The centres of a `grid` x `grid` lattice of cells over the polygon's
/// bounding box that lie inside it (row by row in x, then y): an even
/// sampling of its area.
Polygon2 GridPointsInside(const Polygon2& polygon, int grid);

/// The mean distance of a polygon's area from its area centroid, in metres (0
/// for a degenerate polygon): under uniform pressure, the body's largest
/// friction moment over its largest friction force. Sampled on a 64 x 64 grid
/// over its bounding box (within 1% for a box or a disk).
double MeanDistanceFromCentroid(const Polygon2& polygon);

/// Even-odd point-in-polygon test for a simple polygon.
bool PolygonContains(const Polygon2& polygon, const Eigen::Vector2d& p);

/// The point of segment ab nearest to `p` (a, when the segment is a point).
Eigen::Vector2d ClosestOnSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                 const Eigen::Vector2d& b);

/// Distance from `p` to the polygon's outline, whether `p` is inside or out
/// (+inf for an empty polygon).
double DistanceToOutline(const Polygon2& polygon, const Eigen::Vector2d& p);

/// Distance from `p` to the polygon's area: 0 inside, else to its outline.
double DistanceToPolygon(const Polygon2& polygon, const Eigen::Vector2d& p);

}  // namespace hv
