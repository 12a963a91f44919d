#pragma once
// Keeping the graph true to what the pushes showed: objects move (their
// geometry follows the measured rigid motion), and what the volume saw as one
// object splits in two when its marks move with two different rigid motions
// (the paper's 6.1: two touching blocks of the same height), or in two
// layers when a push moved its top and left what stood under it.

#include <optional>
#include <string>
#include <vector>

#include "solver/core/result.h"
#include "solver/core/sensor_data.h"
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

/// What a push that moved an object's top part left where the object was.
struct LeftBehindOptions {
  double inside_m = 0.002;  ///< returns this far inside where it was (the outline's error)
  double clear_m = 0.004;   ///< and this far from where it is now, and from other objects
  /// A neighbour's carved footprint may fall short of it (random-21: a
  /// taller box's footprint took 7 mm of its lower neighbour's, whose side
  /// showed there): returns up to a neighbour's top this near its footprint
  /// are its top or its side, seen aslant.
  double neighbour_top_m = 0.015;
  double part_min_m = 0.005;  ///< each layer at least this tall (the range noise is 0.3 mm)
  int min_returns = 20;       ///< returns on the surface left behind
  /// Of the returns between the base and the top, the share on that surface
  /// (the rest: the lower layer's sides, seen aslant).
  double min_share = 0.3;
  double spread_m = 0.003;  ///< the surface's returns lie this near its height
  bool IsValid(std::string* why) const;
};

/// Another object, as it stands.
struct Neighbour {
  Polygon2 footprint;
  double top_m = 0;
};

struct LeftBehind {
  double top_m = 0;  ///< the height of the surface left behind, m above the floor
  int returns = 0;   ///< the returns on it
  int vacated = 0;   ///< the returns where it was and no longer is
};

/// A surface that a push left behind: in a top range image taken after it,
/// the returns inside `was` (the object's footprint where the part left
/// behind stands) but clear of `now` (its footprint after the push) and of
/// `others` (every other object, and its top's height around it: see
/// `LeftBehindOptions::neighbour_top_m`), of which enough stand at
/// one height between `base_m` and `top_m`. nullopt: none, or too few
/// returns to tell.
std::optional<LeftBehind> FindLeftBehind(const RangeImage& after, const Polygon2& was,
                                         const Polygon2& now, double base_m, double top_m,
                                         const std::vector<Neighbour>& others,
                                         const LeftBehindOptions& options);

/// Where a child on a carrier was and no longer is, inside the carrier's
/// footprint, clear of `now` and of `others`, in a top range image taken
/// after the push: the returns on the carrier's top and those well below it
/// (`LeftBehindOptions::part_min_m` or more), where the carrier's base shows.
struct UnderChild {
  int on_top = 0, below = 0;
};
UnderChild LookUnderChild(const RangeImage& after, const Polygon2& was, const Polygon2& now,
                          const Polygon2& carrier, double carrier_top_m,
                          const std::vector<Neighbour>& others, const LeftBehindOptions& options);

/// The child `child` takes the part of its carrier that stood under `was`
/// (its footprint where the scan saw it): that part was the child's own lower
/// part, which the scan gave to the carrier it stood flush against. The child
/// then reaches down to the carrier's base and stands on what the carrier
/// stands on, beside it; its arc starts afresh. The carrier loses the
/// half-plane beyond `was`; it can be picked up if it carries nothing else.
Result<bool> TakeLowerPart(model::Model* model, const std::string& child, const Polygon2& was);

/// Splits object `id` in two layers: a new node under it, with footprint
/// `was` from its base up to `height_m`, takes its support arc (unknown) and
/// its neighbours on the same base; `id` keeps its footprint above
/// `height_m` and stands on the new node, with its arc's constraint and
/// pushes. `kept` is `id`, `added` the new node.
Result<SplitOutcome> SplitUnder(model::Model* model, const std::string& id, const Polygon2& was,
                                double height_m);

/// Stands object `child`, which its support arc put on the floor, on object
/// `carrier` instead, whose top lies at the child's base (within 5 mm) or
/// above it: the child's volume below that top was never seen (carved under
/// an overhang), so the child keeps only what is above it. The arc starts
/// afresh (unknown, no pushes: those were relative to the floor). The carrier
/// is taken as solid under its footprint, which grows to the hull of both
/// where it does not reach under the child's centroid. The child may move over the
/// carrier's top. Its adjacencies with anything not on the carrier (the
/// carrier itself, its old neighbours on the floor) and the carrier's free arc
/// (what carries cannot be picked up) go.
Result<bool> StandOn(model::Model* model, const std::string& child, const std::string& carrier);

}  // namespace hv::learn
