#pragma once
// Keeping the graph true to what the pushes showed: objects move (their
// geometry follows the measured rigid motion), and what the volume saw as one
// object splits in two when its marks move with two different rigid motions
// (the paper's 6.1: two touching blocks of the same height).

#include <optional>
#include <string>
#include <vector>

#include "solver/core/result.h"
#include "solver/model/model.h"
#include "solver/motion/rigid_fit.h"

namespace hv::learn {

/// Moves an object node's centroid, box, footprint and marks by a world motion.
void MoveNode(model::Node* node, const model::Motion2& motion);

/// Moves a polygon by a world motion.
Polygon2 MovePolygon(const Polygon2& polygon, const model::Motion2& motion);

struct SecondMotionOptions {
  double sigma_m = 1e-4;  ///< noise of one residual component of a still mark
  /// Error of a mark's motion per metre it moved (top heights, calibration;
  /// ClassifyOptions::scale_error): 40 mm of motion at 3x noise missed a
  /// rigid fit of its own body by 0.3 mm (random-2, random-91).
  double relative_error = 0.002;
  /// The least by which the second group's farthest mark must miss the
  /// first group's motion. Measured over 120 random scenes at 1x and 3x: the
  /// bodies that were truly two parted by 7.5 mm or more; one body whose
  /// pair of marks came out a little off, by 1.5 mm (random-82 at 3x; four
  /// more were 0.3 to 0.5 mm off at their nearest mark).
  double distinct_m = 0.002;
};

/// Indices of the marks that move with one rigid motion when the marks as a
/// whole do not (the other group is the rest): nullopt when one motion
/// explains them all, when either group would hold fewer than two marks, is
/// not rigid itself, or when the rest moved by less than
/// `SecondMotionOptions::distinct_m` otherwise than the first group.
std::optional<std::vector<std::size_t>> FindSecondMotion(const motion::Points2& before,
                                                         const motion::Points2& after,
                                                         const SecondMotionOptions& options);

struct SplitOutcome {
  std::string kept;   ///< the node's id, now the part holding group a
  std::string added;  ///< the new node, holding group b
};

/// Splits object `id` along the line that best separates the marks of group
/// a from those of group b (their positions when the node's geometry was
/// measured): footprints, contact polygons, volumes and marks are divided,
/// the new node gets a support arc like the old one (unknown), the two an
/// adjacency arc; arcs to the old node go to the part they concern.
Result<SplitOutcome> SplitNode(model::Model* model, const std::string& id,
                               const motion::Points2& group_a, const motion::Points2& group_b);

}  // namespace hv::learn
