#pragma once
// How is an object held by its parent? The paper's Fig. 9 classes from the
// pushes made on it, two ways:
//
//  - ClassifyByModelSelection (ours): every class is a motion model of the
//    child's marks in its parent's frame, fitted robustly with Ceres over all
//    pushes at once (shared rail direction, shared axis centre); the class is
//    the one with the lowest BIC (chi-square with the measured mark noise plus
//    k ln n), so extra freedom must pay for itself, as the ROS `articulation`
//    models choose. The confidence is the BIC posterior weight.
//  - ClassifyPaper (the baseline): formula (1) and the paper's 5 mm
//    threshold on translation and on the rotation seen at the marks.
//
// Both share the rules that settle an arc (Fig. 9's priorities): stillness
// only means `fixed` after pushes in two directions at least 60 degrees
// apart (a rail across the first push would also stay still); a free motion
// that the force limit stopped, or that stopped translating while the finger
// still pushed, is `bounded`, whose limits need a push towards each side; a round object that never
// moved may be an axis the finger could not turn, so its `fixed` is never confident.

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/constraint_type.h"
#include "solver/model/model.h"
#include "solver/motion/rigid_fit.h"

namespace hv::learn {

/// One push on an arc's child as the classifier sees it.
struct PushObservation {
  motion::Points2 before, after;        ///< the child's marks, parent frame before the push
  Eigen::Vector2d direction{1.0, 0.0};  ///< of the finger, world, unit
  bool blocked = false;                 ///< the force limit stopped the finger
  /// How fast the child's centroid kept up with the finger at the end of the
  /// contact (1: as fast). A bounded object at its stop only turns on; a free
  /// one pushed off its centroid turns away and slows down too, so a slow end
  /// (below ClassifyOptions::doubtful_ratio) counts as a stop only for a push
  /// through the centroid, and asks for one otherwise.
  double end_speed_ratio = 1.0;
  /// How fast it turned over the same stretch, in radians per metre of finger
  /// travel relative to its carrier.
  double end_turn_per_m = 0.0;
  /// At the end of the contact, the cosine between the finger's way and the
  /// line from the finger's centre to the child's centroid (world): a free
  /// disk's centroid keeps about that share of the finger's speed.
  std::optional<double> end_contact_cos;
  /// The angle between the way the child's centroid went over that stretch
  /// and the finger's, [0, pi] (nullopt: it barely moved). A free body goes
  /// the way the finger's force points (ClassifyOptions::free_heading_max_rad).
  std::optional<double> end_heading_rad;
  /// How far the child's centroid was from the finger's line at the end of
  /// the contact (nullopt: not measured). A push through the centroid ends
  /// with an arm when the body turned under the finger.
  std::optional<double> end_arm_m;
  bool through_centroid = false;  ///< the push had (nearly) no moment
  /// The planned arm of the finger's force about the child's centroid: a push
  /// meant to go through it may have had to pass beside it (its way blocked).
  double moment_arm_m = 0.0;
  /// How far the finger went after it touched the child (0: not known).
  double finger_travel_m = 0.0;
  bool touched = true;  ///< the finger met the child
  /// How far the child's marks moved in the world: the mark-to-world mapping's
  /// scale error (ClassifyOptions::scale_error) grows with it.
  double world_motion_m = 0.0;
  /// Uncertainty of each point beyond the marks' noise: the child's or its
  /// carrier's motion came from the outline in range images, not from marks.
  double extra_sigma_m = 0.0;
  /// The child's or its carrier's motion came from its outline in range
  /// images (its marks were hidden): see ClassifyOptions::outline_confidence.
  bool outline_tracked = false;
  /// false when a turn could not have been seen (a round body followed by its
  /// outline): sliding without turning then says nothing about a rail.
  bool turn_seen = true;
  /// false when its own turn could not have been seen (a round body followed
  /// by its outline), whatever its carrier's.
  bool own_turn_seen = true;
  /// The carrier moved, or may have turned on its axis, but its turn could not
  /// be seen (a round outline, or none):
  /// `before`/`after` take it as not turned, so the verdict is a guess.
  bool carrier_turn_assumed = false;
  /// The carrier's motion was not seen at all (no marks, no outline) and was
  /// taken as none, because its own pushes never moved it: the verdict is no
  /// surer than that carrier's `fixed` (nullopt: the carrier's motion was seen).
  std::optional<double> carrier_still_confidence;
  /// A neighbour stopped it, not a bound of its own (the explorer's finding):
  /// the push shows no bound up to there, and says nothing beyond.
  bool stopped_by_neighbour = false;
  /// It stopped touching a neighbour (the explorer's finding, where a push
  /// ended slow, blocked, aside or pressed): it may have jammed against it.
  bool stopped_touching_neighbour = false;
  /// How far its carrier moved at the child's centroid during the push (0 on
  /// the floor): a child pushed through its centroid drags its carrier along
  /// by friction, so a stop relative to a carrier that went too is weaker.
  double carrier_moved_m = 0.0;
  /// The finger's largest contact force over the push, and its median over
  /// the contact (0: not known).
  double peak_force_n = 0.0;
  double median_force_n = 0.0;
  /// How far its carrier went along the push at the child's centroid (world;
  /// 0 on the floor, or where the carrier's motion was not seen).
  double carrier_along_m = 0.0;
  /// How far the child's centroid went along the push, less how far its
  /// carrier went there (world): its slide on the carrier (0 on the floor).
  double slid_on_carrier_m = 0.0;
  /// How far the point it turned about wandered between the frames of the
  /// push (measured in the world, for objects on the floor); nullopt when
  /// not measured.
  std::optional<double> pivot_drift_m;
};

/// What the object looks like to the classifier, as last observed.
struct ChildShape {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< world (parent frame)
  bool round = false;  ///< a disk-like footprint: a push's normal force passes its centre
  /// Not round by IsRound, but near enough that the carving may have squared
  /// a cylinder (MayBeRound): its stillness is no surer than a round one's.
  bool may_be_round = false;
  /// false when its top was hidden (no marks seen on it): its footprint is
  /// the carving's guess under what covers it, so it may be round whatever it
  /// looks like.
  bool top_seen = true;
  /// Two marks or more beyond what one object carries: the scan may have
  /// merged two flush neighbours, and a push held by one part leaves the
  /// other untouched, so its stillness is not settled by one push.
  bool may_be_two = false;
  /// Its largest friction moment over its largest friction force under
  /// uniform pressure (MeanDistanceFromCentroid of its footprint); 0: unknown.
  double friction_radius_m = 0.0;
  /// It stands on another object, not on the floor: bounds are commoner
  /// there (ClassifyOptions::bounded_prior_on_carrier).
  bool on_carrier = false;
};

struct ClassifyOptions {
  double sigma_m = 1e-4;                ///< noise of one residual component
  double scale_error = 0.002;           ///< relative error of mark motions (heights, calibration)
  double axis_center_sigma_m = 0.0015;  ///< an axis turns about its centroid, within this
  double turn_sigmas = 5.0;             ///< an axis must turn by this many sigmas of its angle
  /// An axis's turning centre stays put within this over a push (measured:
  /// 0.01 mm for true axes, 14 mm for a bounded box that turned at its stop).
  double axis_pivot_drift_m = 0.002;
  /// A push that turned it by `axis_steady_turn_rad` or more about a point
  /// within half its friction radius that wandered by at most
  /// `axis_steady_pivot_m` puts the expected axis centre at that point, not
  /// at the scanned centroid (measured over 120 random scenes at 1x and 3x:
  /// at most 1 mm for true axes but one, 2 mm or more for every free push;
  /// the steady ones that were not axes turned by under 0.2 rad about a point
  /// 80 mm or more away, nearly a slide; under a finger with no grip, free
  /// bodies' steady centres lay 1.05 friction radii or more away).
  double axis_steady_pivot_m = 0.001;
  double axis_steady_turn_rad = 0.3;
  double min_direction_change_rad = M_PI / 3;
  /// Still at the force limit under pushes in one direction, one of them with
  /// an arm of `still_once_min_arm_m` or more, a body is fixed at this
  /// confidence without a push in another direction (0: the paper's rule,
  /// always that push; ClassifyPaper keeps it). Only a rail across the push
  /// stays so, or a round axis the finger could not turn, and a round body's
  /// verdict is no surer than `round_fixed_confidence`; one whose top is
  /// hidden always gets the other push (random-8: a covered rail carrier).
  /// Measured over 120 random scenes: of the 99 (3x noise) and 101 (1x)
  /// first pushes that moved nothing, 91 and 92 were on fixed bodies, 5 and
  /// 7 on round axes, 2 and 1 on bounded ones at a stop, and 1 each on a
  /// rail. Of those held at the force limit with a 10 mm arm or more, over
  /// seeds 1 to 240 and 361 to 600 at 1x and 3x, 224 were fixed, 3 rails and
  /// 1 an axis.
  double still_once_confidence = 0.85;
  double still_once_min_arm_m = 0.005;
  double paper_threshold_m = 0.005;  ///< the paper's 5 mm (ClassifyPaper only)
  /// The most a verdict resting on a turn nobody could see is worth: a round
  /// object's stillness, or a child whose round carrier moved.
  double round_fixed_confidence = 0.5;
  /// The most a verdict resting on an outline's motion is worth. An outline
  /// fit can settle in a wrong turn: a thin carrier that only shows its two
  /// ends under the box it carries (random-4) seemed to turn 10 degrees on its
  /// rail and was called bounded at 1.00; a covered axis carrier drifted and
  /// was called bounded (random-30). Its residual does not show that.
  double outline_confidence = 0.75;
  int min_marks = 2;                 ///< fewer marks seen: the push says nothing
  double min_rail_travel_m = 0.005;  ///< a rail slid less than this is slid along again
  /// The confidence of "fixed" for a body that slid less than
  /// `min_rail_travel_m` along one line both ways and across it: the rail
  /// model may fit its noise better, but a rail shorter than the slide is
  /// all it could be.
  double held_both_ways_confidence = 0.8;
  /// A rail seen by its outline (points sigma s, longest slide L) knows its
  /// direction to about sqrt(2) s / L; above this it is slid along once more
  /// (random-8: 0.4 mm over 11.3 mm, 2.9 degrees, and it came out 2.9 off).
  double rail_direction_sigma_rad = 0.5 * M_PI / 180;
  /// A free slide does not exclude bounds beyond it (Fig. 9's priority 3):
  /// with this prior share p of bounded among the objects that slide, their
  /// stops spread evenly up to `bound_range_m`, a slide of D leaves
  /// P(bounded) = p s / (p s + 1 - p), s = 1 - D / range. p is measured: 76
  /// bounded of 246 free or bounded over 120 random scenes. (At 0.2, without
  /// the normalisation, free verdicts called 0.90 to 0.95 were wrong 6 times
  /// in 41 there: bounded objects that slid 15 mm inside their limits.)
  double bounded_prior = 0.3;
  /// The same share among children standing on another object: 145 bounded
  /// of 301 free or bounded over seeds 1-240 and 361-720 (on the floor 264 of
  /// 897, where the flush neighbours the generator adds are all free). With
  /// the floor's prior, 6 of the 9 children called free at 0.77 to 0.80 after
  /// a short slide whose check had no room were bounded. (Over those seeds at
  /// 1x and 3x it changed no arc: it makes such verdicts less sure, and checks
  /// a child's single slide of 18.5 to 22 mm.)
  double bounded_prior_on_carrier = 0.48;
  double doubtful_ratio = 0.3;  ///< a slower end: a stop (through the centroid), or a doubt
  /// A push with a moment whose end was slower than this met a bound. A free
  /// object pushed quasi-statically at an arm a from its centroid turns about
  /// a point c^2 / a beyond it (c: its largest friction moment over its
  /// largest friction force, about 0.38 L for a uniform square of side L), so
  /// its centroid keeps c^2 / (a^2 + c^2) of the contact's speed: about 0.2
  /// for a square pushed at a corner, less where the finger slides along a
  /// face. Measured over 120 random scenes at 1x noise: of the pushes with a
  /// moment that slowed below `doubtful_ratio`, no free object's ended below
  /// 5%, and 16 of 41 bounded objects' did.
  double stall_ratio = 0.05;
  /// A push with a moment that slowed below `doubtful_ratio` but whose end
  /// turn says it still slid freely needs no check push through the
  /// centroid. Per metre of finger, a free body keeps s = c^2 / (a^2 + c^2) of
  /// it at its centroid and turns by w = a / (a^2 + c^2) (c: its friction
  /// radius), so sqrt(s (1 - s)) / w is c whatever the arm a, and more where
  /// the finger slides along an oblique face; a body whose bound holds its
  /// centroid turns about it, which takes that towards 0. Measured over 120
  /// random scenes, in units of c: free objects 1.1 to 6.7, bounded 0.1 to 2.2
  /// at 1x and 3x noise. Above `free_turn_radius_ratio` the slowdown is a turn
  /// (0: never), if the end turned by at least `min_end_turn_per_m`: a body
  /// that barely turned says nothing by it (a disk's normal force passes its
  /// centre).
  double free_turn_radius_ratio = 2.5;
  double min_end_turn_per_m = 1.5;
  /// A round body turns only by the finger's friction, held or not: it must
  /// also have kept this share of the speed its contact normal allows a free
  /// disk (PushObservation::end_contact_cos). Measured: free disks 0.6 to 1.0.
  double round_follow_ratio = 0.5;
  /// Below this (in units of c, and under `doubtful_ratio`), it turned about
  /// a centroid that a bound held: a stop, with no check push. A free body
  /// cannot (1 in theory; the least measured was 1.1), bounded ones went
  /// down to 0.1 (0: never).
  double held_turn_radius_ratio = 0.6;
  /// A push with a moment whose child's centroid went off at more than this
  /// to the finger's way at the end met a bound on one axis and slid along
  /// the other. Quasi-statically a free body's centroid goes the way the
  /// contact force points (exactly for a slide, nearly so with a turn: the
  /// ellipsoidal limit surface); where the finger slides along a face its
  /// friction tilts that force towards the finger's way, so it stays within
  /// 90 degrees less the finger's friction angle (63 degrees at friction 0.5).
  /// Measured over 120 random scenes at 1x and 3x noise, ends that moved at
  /// least 5% of the finger: free objects at most 1.13 rad, bounded ones at
  /// their stop up to pi, 1.2 or more for 47 of them (pi: never).
  double free_heading_max_rad = 1.3;
  /// A stop seen only so, at no more than 90 degrees, is a bound no surer
  /// than this: the cone above rests on the finger's grip (90 degrees less
  /// its friction angle), and a finger with none pushes along the face
  /// normal, up to 90 degrees off its way (no force a finger exerts points
  /// farther: it does work on what it pushes).
  double aside_stop_confidence = 0.85;
  double bound_range_m = 0.025;
  /// A stop farther than `bound_range_m` along either axis from where the
  /// scan saw the body (a bound is a box on the axes, see the scene format)
  /// is no bound of its own but something the model does not hold: a
  /// neighbour the scan merged with it and a split cut short, a corner it
  /// jammed in (random-177: a free box blocked 28 mm out along y, then slid
  /// 43 mm back, was bounded at 1.00). A free verdict that set such a stop
  /// aside is no surer than this. (Measured as the distance instead, the rule
  /// set aside the stops of 5 bounded objects at the corners of their bounds,
  /// 25 to 27 mm away. Along the axes it set aside 2 over seeds 1 to 240 at
  /// 1x, each where the scan or a carrier's lost marks had put the body
  /// 30 mm out.)
  double beyond_bounds_confidence = 0.75;
  /// A bounded verdict whose body never went farther than this from where
  /// the scan saw it is no surer than `tiny_bounds_confidence`: held that
  /// near, it may be jammed against a neighbour, or an axis or fixed body
  /// that gave a little (3 such verdicts over seeds 1 to 240 at 1x, all
  /// wrong: a rail and two axes).
  double tiny_bounds_m = 0.003;
  double tiny_bounds_confidence = 0.75;
  /// A stop of a body whose motions over two pushes or more a turn about one
  /// point explains within this of the free fit's BIC is an axis's, not a
  /// bound's: a body turning about a pivot at or near its centroid slows as
  /// one held at a bound does, and a push back through the centroid does not
  /// move it either. Among the final bounded verdicts of seeds 1-240 and
  /// 361-720 at 1x and 3x with an axis fit, 8 axes and 2 fixed bodies lay
  /// within 100 and no bounded one (the nearest at 138). 0: never.
  double axis_over_bounded_bic = 100;
  double axis_over_bounded_confidence = 0.75;
  /// A free slide that leaves P(bounded) above this (see `bounded_prior`)
  /// after one push is checked by a push back through the centroid: a short
  /// slide, often that of a child whose carrier's top allowed only a short
  /// push, or of a body that turned away under the finger (1: never). At 0.2
  /// over 120 random scenes, 14 bounded objects at 3x noise (and 17 at 1x)
  /// were called free; at 0.1 the check found 5 and 3 more (with the pushes
  /// that `still_once_confidence` saves: 1.48 per object either way).
  double check_slide_bounded = 0.1;
  /// A stop seen only relative to a carrier that moved more than
  /// `dragged_carrier_m` with it is a bound no surer than this. A free child
  /// pushed through its centroid can drag its free carrier by friction and
  /// keep up only a fifth of the finger relative to it (random-90 obj7).
  /// Measured over 120 random scenes: such stops were true bounds 11 of 12
  /// times at 1x noise, 18 of 20 at 3x.
  double dragged_carrier_m = 0.003;
  double dragged_stop_confidence = 0.85;
  /// A bound seen only in stops where it touched a neighbour is no surer
  /// than this: a body turning under a push with a moment can swing a corner
  /// into a neighbour beside or behind it and jam (random-178: a thin free
  /// box flush against a rail box, blocked at the force limit, bounded at
  /// 1.00). Over seeds 1 to 240 at 1x, 6 verdicts were so: 4 true bounds, an
  /// axis and that free box.
  double touching_stop_confidence = 0.85;
  /// A child pushed through its centroid whose carrier went along by this
  /// share of the finger's travel or more, while the child slid on it by
  /// less than `took_carrier_child_share`, slid to a bound and took its
  /// carrier on (a free child either slides on its carrier, which friction
  /// barely moves, or sticks to it from the start). Measured over 120
  /// random scenes at 1x and 3x: such pushes on free children took their
  /// carriers 0.22 of the finger's travel at most, and slid on them 0.51 or
  /// more; bounded ones that were called free took theirs 0.26 to 0.65.
  double took_carrier_share = 0.3;
  double took_carrier_child_share = 0.5;
  /// A push through the centroid whose force rose, short of the force limit,
  /// to `held_force_ratio` times its median over the contact and to at least
  /// `held_force_min_n`, where no neighbour stood in the way, pressed it
  /// against a bound (the finger then slid off as it turned). Measured over
  /// 120 random scenes at 1x and 3x: such pushes on free and rail bodies
  /// rose to 3.8 times the median at most where no neighbour stopped them;
  /// bounded ones that were called free, 13 and 21 times.
  double held_force_ratio = 8.0;
  double held_force_min_n = 3.0;
  /// A stop seen only in pushes through the centroid that had to pass more
  /// than `off_centre_arm_ratio` friction radii beside it is a bound no surer
  /// than this: at an arm a a free body turns and keeps at most
  /// c^2 / (a^2 + c^2) of the finger, less where the finger slides along a
  /// face (random-120 at 3x: a free box pushed 8.9 mm beside its centroid, c
  /// 13.4 mm, kept 20% and was called bounded at 1.00). So is one whose push
  /// ended that far beside it (PushObservation::end_arm_m), or whose end was
  /// not seen: the body turned under the finger, and the push no longer went
  /// through it. A finger with no grip cannot hold a free body on its line
  /// (random-12: a free box turned off it, kept 26% and was called bounded
  /// at 1.00); a bound that holds the centroid turns the body too, so a
  /// bounded one often ends so as well.
  double off_centre_arm_ratio = 0.5;
  double off_centre_stop_confidence = 0.85;
  /// So is one whose centroid went off at more than this (and at most 90
  /// degrees) to the finger's way: the finger met a face oblique to it,
  /// beyond its grip, and the force missed the centroid.
  double off_line_heading_rad = 0.35;
  /// A push through the centroid that ended within `centred_arm_ratio`
  /// friction radii of its centroid, whose centroid went off at more than
  /// `centred_heading_rad` (and at most 90 degrees) and kept less than
  /// `centred_aside_ratio` of the finger, slid along a bound: a free body the
  /// finger stays centred on goes its way at its speed, and one the finger
  /// cannot hold there turns off it (random-28: a bounded box, 0.4 mm from
  /// the finger's line, went off at 41 degrees at 46% of the finger and was
  /// called free at 0.86; random-223: 0.12 friction radii off the line, 31
  /// degrees, 53%, free at 0.91). Over seeds 1-240 at 1x and 3x, the pushes
  /// through the centroid that went off at more than 20 degrees ended 0.22
  /// friction radii away or less (bounded boxes) or 0.4 and more (free ones).
  /// A finger with no grip pushes a free body along an oblique face's normal
  /// (random-66 at 3x under it: 0.1 friction radii, 25 degrees, 42%), so the
  /// stop is capped at `off_centre_stop_confidence`.
  double centred_arm_ratio = 0.25;
  double centred_heading_rad = 0.52;
  double centred_aside_ratio = 0.6;
  /// Marks that no rigid motion per push explains (the free fit's chi-square
  /// per degree of freedom above `max_rigid_misfit`) are not one body: most
  /// often two objects the scan took as one, with too few marks on one of
  /// them to split it (random-103: an axis and a free box, called bounded at
  /// 1.00). The verdict is then no surer than `non_rigid_confidence`: over
  /// 120 random scenes at 1x and 3x noise, 19 of the 21 verdicts above it
  /// were right, and the 2 wrong ones were at 1.00.
  /// A free verdict from pushes one of which a neighbour stopped is no surer
  /// than this: a bound beyond the neighbour is not excluded (random-50 under
  /// occluded marks at 3x: a bounded box pushed back into its neighbour was
  /// free at 0.90).
  double neighbour_stop_confidence = 0.85;
  double max_rigid_misfit = 10.0;
  double non_rigid_confidence = 0.85;
  bool IsValid(std::string* why) const;
};

/// A push through the centroid that pressed the body against a bound: its
/// force rose as ClassifyOptions::held_force_ratio says, short of the force
/// limit, with no neighbour in the way.
inline bool PressedAgainstABound(const PushObservation& p, const ClassifyOptions& o) {
  return p.through_centroid && !p.blocked && !p.stopped_by_neighbour && p.median_force_n > 0 &&
         p.peak_force_n >= std::max(o.held_force_min_n, o.held_force_ratio * p.median_force_n);
}

/// What the arc needs next. kNone: nothing (settled), or, unsettled, no push
/// would tell more (the arc stays unknown with its reason).
enum class NextPush { kNone, kRetry, kOtherDirection, kBoundedSide, kAlongRail };

struct Verdict {
  model::Constraint constraint;  ///< type, confidence, parameters, reason
  bool settled = false;
  NextPush next = NextPush::kRetry;
  Eigen::Vector2d next_direction = Eigen::Vector2d::Zero();  ///< kBoundedSide, kAlongRail
  /// Unsettled, but the constraint stands as it is (with its confidence) if
  /// the next push cannot be made: that push only checks it.
  bool stands_unchecked = false;
  /// A check of a slowdown or of a short slide (kBoundedSide on a body not
  /// yet bounded): where the body now stands from where the scan saw it
  /// (parent frame, as `next_direction`). With BoundReach it tells how far a
  /// check must slide to pass any bound back, and how soon one the same way
  /// again meets the near bound.
  std::optional<Eigen::Vector2d> check_offset;
  /// BIC of fixed, rail, axis, free (model selection only; +inf when not fitted).
  std::array<double, 4> bic{};
  int usable_pushes = 0;
};

/// How far along `direction` from `offset` a body may slide before a bound
/// stops it, at most, when its bounds lie within `bound_range_m` of the
/// origin on each axis (a box about where the scan saw it): the least over
/// the axes the direction has a part along. 0 where it is already past one.
double BoundReach(const Eigen::Vector2d& offset, const Eigen::Vector2d& direction,
                  double bound_range_m);

Verdict ClassifyByModelSelection(const std::vector<PushObservation>& pushes,
                                 const ChildShape& shape, const ClassifyOptions& options = {});

Verdict ClassifyPaper(const std::vector<PushObservation>& pushes, const ChildShape& shape,
                      const ClassifyOptions& options = {});

}  // namespace hv::learn
