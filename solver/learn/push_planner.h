#pragma once
// Where and which way to push an object (the paper's 5.2): the finger path
// that gives the largest moment about the object's centroid, so one push
// shows all three degrees of freedom, subject to what a real finger needs:
// it starts outside every object, reaches the contact without touching
// anything else at its height, and pushes the object into its free space
// rather than into a neighbour. Later pushes follow the classifier's asks:
// another direction (rail against fixed), or a side of a bounded object.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/result.h"
#include "solver/model/model.h"

namespace hv::learn {

struct PushIntent {
  enum class Kind {
    kMaxMoment,        ///< the first push
    kNewDirection,     ///< max moment, at least 60 degrees from every direction in `avoid`
    kThroughCentroid,  ///< along `direction` through the centroid (a bounded side)
  };
  Kind kind = Kind::kMaxMoment;
  std::vector<Eigen::Vector2d> avoid;
  Eigen::Vector2d direction{1.0, 0.0};
  double travel_m = 0.02;  ///< finger travel after contact
  /// Max moment only: a contact far from this point, and a push not towards
  /// it (a node that may be two objects, held where an earlier push met it:
  /// its other part is pushed next; see push_planner.cc's kFarPartShare).
  std::optional<Eigen::Vector2d> far_from;
};

struct PlannerOptions {
  double finger_radius_m = 0.005;
  double standoff_m = 0.02;        ///< the finger starts this far before the contact
  double clearance_m = 0.002;      ///< from anything it must not touch
  double finger_friction = 0.5;    ///< assumed: sets which contacts can turn a round object
  double workspace_half_m = 0.35;  ///< the finger stays over the table (+ margin)
  double reach_m = 1.2;            ///< from the arm base under the table centre
  double min_direction_change_rad = M_PI / 3;
  int directions = 36;
  int offsets = 21;
  bool IsValid(std::string* why) const;
};

struct PushPlan {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< finger centre, outside every object
  Eigen::Vector2d direction{1.0, 0.0};
  double travel_m = 0.02;
  Eigen::Vector2d contact = Eigen::Vector2d::Zero();  ///< expected contact on the footprint
  double moment_arm_m = 0.0;                          ///< of the expected contact force
  bool keeps_free_space = true;                       ///< false when no push avoided its neighbours
};

Result<PushPlan> PlanPush(const model::Model& model, const std::string& object,
                          const PushIntent& intent, const PlannerOptions& options = {});

/// How disk-like a footprint (a convex hull) is: its area over that of the
/// circle through its farthest point from the centroid (a disk 1, a square
/// 0.64), and over that of the smallest rectangle around it (a disk pi/4, a
/// box 1).
struct Roundness {
  double circle_fill = 0.0;
  double rect_fill = 1.0;
};
Roundness MeasureRoundness(const Polygon2& footprint);

/// True when the footprint is disk-like (a push's normal force passes its centre).
bool IsRound(const Polygon2& footprint);
/// True when it is near enough a disk's that the carving may have squared a
/// cylinder's (IsRound's margin, widened): what rests on its not being round
/// is not sure.
bool MayBeRound(const Polygon2& footprint);

}  // namespace hv::learn
