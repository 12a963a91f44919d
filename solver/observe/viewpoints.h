#pragma once
// Viewpoint planning (paper 3.1): from the top range image, the objects'
// extent and plane of symmetry, then the four side viewpoints.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "solver/core/footprint.h"
#include "solver/core/result.h"
#include "solver/core/sensor_data.h"

namespace hv::observe {

struct ViewpointOptions {
  double object_clearance_m = 0.004;     ///< returns higher than this above the floor are objects
  double standoff_margin_m = 0.05;       ///< extra distance beyond what the field of view needs
  double min_sensor_height_m = 0.05;     ///< the arm does not go lower
  double fov_rad = 50.0 * M_PI / 180.0;  ///< the sensor's narrower field of view
  int min_object_points = 30;            ///< fewer returns than this: "no objects seen"
  /// The arm holds the sensor at most this far from the table centre
  /// (devices::Manipulator::kReachM): a side view that would stand farther
  /// back is brought in along its line to just within it.
  double max_reach_m = 1.2;
  bool IsValid(std::string* why) const;
};

/// What the top view tells: where the objects are and how they are laid out.
struct SceneExtent {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< centroid of the object points (xy)
  double symmetry_axis_rad =
      0.0;                      ///< direction of the plane of symmetry (the points' principal axis)
  double width_along_m = 0.0;   ///< extent along the symmetry axis (the paper's x_width)
  double width_across_m = 0.0;  ///< extent across it (y_width)
  double height_m = 0.0;        ///< highest return (z_height)
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();  ///< world box
  int object_points = 0;
};

struct ViewpointPlan {
  SceneExtent extent;
  /// front, rear, left, right: world_T_sensor looking at the objects' centre.
  std::array<Eigen::Isometry3d, 4> sides;
  /// Per side, how much nearer than the field of view asks it stands to keep
  /// within the arm's reach (0: as planned); its view may cut off the far ends.
  std::array<double, 4> brought_in_m{};
  static constexpr std::array<const char*, 4> kNames{"front", "rear", "left", "right"};
};

/// Fails with a reason when the top view sees no objects or has no returns.
Result<ViewpointPlan> PlanViewpoints(const RangeImage& top, const ViewpointOptions& options = {});

/// A body seen from above as a footprint between two heights.
struct Standing {
  Polygon2 footprint;
  double base_m = 0, top_m = 0;
};

struct BodyViewOptions {
  double distance_m = 0.35;                  ///< from the body's centre to the sensor
  double elevation_rad = 45.0 * M_PI / 180;  ///< of the line of sight above the horizontal
  double max_reach_m = 1.2;                  ///< as ViewpointOptions
  double min_sensor_height_m = 0.05;
};

/// A view down onto one body from the side, which sees its vertical sides
/// (the top view sees only the rim of a top its child covers). Of the
/// directions towards its corners (towards the compass points for a round
/// or many-cornered footprint), each showing two sides of a box, the one
/// where the fewest of the lines of sight from its sides are cut by `others`;
/// nullopt where none is within the arm's reach.
std::optional<Eigen::Isometry3d> SideViewOf(const Standing& body,
                                            const std::vector<Standing>& others,
                                            const BodyViewOptions& options = {});

}  // namespace hv::observe
