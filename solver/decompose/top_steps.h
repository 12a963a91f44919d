#pragma once
// Flush neighbours the volume cannot part, told apart by their tops.
//
// Two objects standing flush against each other whose heights differ by less
// than two voxels (4.7 mm) are one cross-section in every slice but the
// ragged top: the decomposition keeps them as one part (random-6: boxes of
// 39.5 and 35.3 mm along a 96 mm side). The top view's range image resolves
// the step (0.3 mm noise; at 3x, 0.9 mm, on the median height of the returns
// around each): the part's top shows two flat levels, each on its own side of
// a straight line. Such a part is split along that line into two
// parts on the same carrier, adjacent to each other. Same-height neighbours
// show one level and stay one part: only a push tells them apart (paper 6.1).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/decompose/decompose.h"

namespace hv::decompose {

struct TopStepOptions {
  /// Levels at least this far apart (7 x the default range noise; each
  /// level's spread must also stay under a quarter of the gap). At 3 mm,
  /// flush boxes 2.5 mm apart in height stayed one object (random-438).
  double min_step_m = 0.002;
  double window_below_voxels = 3.0;   ///< returns down to this far below a part's top count
  double window_above_voxels = 2.5;   ///< and up to this far above it (a child is 10 mm higher)
  double edge_margin_voxels = 1.0;    ///< returns this near a top's outline do not count
  double median_radius_voxels = 1.0;  ///< each height the median of the returns this near it
  int min_points = 40;                ///< returns on each level, at least
  double min_share = 0.1;             ///< and this share of the part's returns
  double max_misplaced_share = 0.05;  ///< returns on the wrong side of the line, at most
  bool IsValid(std::string* why) const;
};

/// One split: part `part` became `part` (the higher level) and `part + 1`.
struct TopStep {
  int part = -1;
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  ///< towards the higher level
  double offset = 0.0;                               ///< the line: normal . p = offset
  double high_m = 0.0, low_m = 0.0;                  ///< the two levels' median heights
  int points = 0, misplaced = 0;
};

/// Splits every part of `d` whose top, in `top_points` (the top view's
/// returns, world frame), shows two levels on either side of a line; the
/// parts after a split are renumbered, children go with the half they stand
/// on, and adjacency and free spaces are recomputed (RelateParts). Returns the
/// splits made, in the new numbering.
std::vector<TopStep> SplitFlushSteps(const std::vector<Eigen::Vector3d>& top_points, double voxel_m,
                                     const Eigen::Vector2d& workspace_m, double adjacency_gap_m,
                                     const TopStepOptions& options, Decomposition* d);

}  // namespace hv::decompose
