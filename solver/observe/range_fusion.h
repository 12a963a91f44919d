#pragma once
// Range images with many dropped returns: how many, and several captures of
// one view fused into one. A sensor that drops 20% of its pixels at random
// drops 4% in two fused captures and under 1% in three.

#include "solver/core/sensor_data.h"

namespace hv::observe {

/// The share of pixels that dropped their return at random, from the holes
/// whose four neighbours all returned (random dropout leaves such single
/// holes; the edges of the table and shadows leave connected regions). Near 0
/// for a clean image.
double EstimateDropout(const RangeImage& image);

/// Fills the pixels of `into` that have no return with those of `other`, a
/// capture of the same view from the same pose. Returns how many it filled.
/// @pre same intrinsics and pose.
int FillMissingReturns(RangeImage* into, const RangeImage& other);

}  // namespace hv::observe
