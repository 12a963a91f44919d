#pragma once
// Ground truth for accuracy evaluation (tests only: the pipeline never sees it).

#include "devices/world/solids.h"
#include "solver/carve/volume.h"

namespace hv::testing {

/// Signed distance from a world point to a solid (negative inside).
double SignedDistanceToSolid(const world::Solid& s, const Eigen::Vector3d& p_world);

/// Intersection over union of the volume's body voxels and the voxels whose
/// centres lie inside a true solid.
double BodyIoU(const carve::Volume& volume, const world::Snapshot& truth);

}  // namespace hv::testing
