#pragma once
// Decomposition into objects (paper 4.1, 4.2) and free spaces (4.3).
//
// The body voxels are sliced horizontally. Slice by slice, each connected
// cross-section either continues the object below it (the same outline
// within a two-voxel band), or starts a new object: on a contact plane,
// where the cross-section shrinks inside the one below (the level of the
// concave L-joint edges), the new object is carried by the one below; where
// it overhangs, likewise; and where a taller part stands flush against the
// outline of a lower one over most of its boundary, it is a taller
// neighbour, and the columns under it are given to it down to the shared
// base. Same-height objects that touch are one cross-section all the way
// up: the volume cannot tell them apart (the paper's 6.1 case); pushing does.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/carve/volume.h"
#include "solver/core/footprint.h"
#include "solver/core/result.h"

namespace hv::decompose {

struct DecomposeOptions {
  int outline_band_voxels = 2;  ///< outlines within this many voxels are "the same"
  double flush_fraction = 0.5;  ///< boundary share flush with the part below: a taller neighbour
  int min_object_voxels =
      150;  ///< smaller parts (~2 cm^3 at 2.3 mm) are fragments: merged or dropped
  int min_thickness_voxels = 3;  ///< parts thinner than this in x or y are fragments too
  int min_height_voxels = 2;     ///< and parts with fewer layers of their own (a ragged top layer)
  double adjacency_gap_voxels = 1.5;  ///< footprints closer than this touch
  bool IsValid(std::string* why) const;
};

struct Part {
  int parent = -1;  ///< index into the parts; -1 is the floor
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero(), bbox_max = Eigen::Vector3d::Zero();
  double base_height = 0.0;  ///< the contact plane it stands on
  double top_height = 0.0;
  double volume = 0.0;
  int voxels = 0;
  Polygon2 footprint;  ///< convex hull of its cells up to its top, world, counter-clockwise
  Polygon2 contact;    ///< convex hull of its lowest slice: where it touches what carries it
  Polygon2 top;        ///< convex hull of its highest slice
};

struct Decomposition {
  std::vector<Part> parts;                    ///< carriers before what they carry
  std::vector<std::pair<int, int>> adjacent;  ///< pairs on the same carrier whose footprints touch
  std::vector<Polygon2> free_space;           ///< per part: where it may move on its carrier
  std::vector<double> contact_planes;         ///< heights with concave edges (the floor at 0)
};

/// Fails with a reason when the volume holds no object.
Result<Decomposition> Decompose(const carve::Volume& volume, const Eigen::Vector2d& workspace_m,
                                const DecomposeOptions& options = {});

/// Recomputes `d`'s adjacency and free spaces (paper 4.3) from its parts:
/// footprints within `adjacency_gap_m` on the same carrier touch, and each
/// part's free space is its carrier's top (the table within `workspace_m`
/// for the floor) cut halfway towards each neighbour. Decompose ends with it.
void RelateParts(const Eigen::Vector2d& workspace_m, double adjacency_gap_m, Decomposition* d);

/// Convex hull (Andrew's monotone chain), counter-clockwise, no repeated point.
Polygon2 ConvexHull(Polygon2 points);
/// `polygon` (convex) clipped to the half-plane n . p <= c.
Polygon2 ClipToHalfPlane(const Polygon2& polygon, const Eigen::Vector2d& n, double c);
/// Distance between two convex polygons (0 when they overlap) and the closest points.
double ConvexDistance(const Polygon2& a, const Polygon2& b, Eigen::Vector2d* on_a = nullptr,
                      Eigen::Vector2d* on_b = nullptr);

}  // namespace hv::decompose
