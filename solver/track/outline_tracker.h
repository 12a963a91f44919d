#pragma once
// The rigid 2-D motion of a body whose marks cannot be seen (a carrier whose
// top is covered by what it carries), from range images of one or more views,
// each taken before and after a push: its outline (the sides the sensor sees,
// and where its top drops to something lower) is fitted from the images
// before to those after (trimmed ICP, several starts). It is coarser than the marks (the range
// sensor's pixels are millimetres wide), so it comes with its own uncertainty.

#include <optional>
#include <utility>
#include <vector>

#include "solver/core/footprint.h"
#include "solver/core/result.h"
#include "solver/core/sensor_data.h"
#include "solver/model/model.h"

namespace hv::track {

struct OutlineOptions {
  double height_band_m = 0.004;   ///< a return this close below the top is the top
  double search_radius_m = 0.07;  ///< how far the body may have gone during the push
  int min_points = 24;            ///< fewer outline pixels: the outline tells nothing
  double max_rms_m = 0.002;       ///< a worse fit is not this body
  /// After the push, outline points this near a neighbour's footprint are the neighbour's.
  double neighbour_margin_m = 0.002;
  /// The least uncertainty claimed for a moved point: outline_test's random
  /// boxes land their corners 0.52 mm RMS from the truth.
  double min_sigma_m = 4e-4;
  /// A fit that puts each of the body's marks within this of where it was
  /// seen agrees with them (TrackOutline's `marks`).
  double mark_agree_m = 0.003;
  /// A fit that agrees with the marks is taken over the one chosen only where
  /// it has at least this share of the chosen fit's points within 3 mm: with one mark,
  /// any fit that turns about it agrees (random-115 with the side view taken
  /// first: a fit with 36 of 224 points within 3 mm put a pinned box 57 mm
  /// from its pin; the fits that marks rightly chose on seeds 601-720 kept 85% and 99%).
  double mark_fit_inlier_share = 0.5;
  /// A view from the side keeps one outline point per square cell this wide
  /// (its rows of pixels down a vertical side fall on one line in x, y).
  double side_cell_m = 0.001;
  /// A view from the side whose image after the push shows fewer outline
  /// points than this share of those before is left out.
  double side_kept_share = 0.5;
  /// Iterations of each ICP fit.
  int icp_iterations = 30;
  /// LocateFootprint's ICP iterations: its footprint's points slide slowly
  /// along the image's edges (in 30 a fit can stop 2.5 degrees short).
  int footprint_icp_iterations = 100;
  /// LocateFootprint: the footprint's edges are sampled this far apart.
  double footprint_step_m = 0.001;
  /// LocateFootprint: a worse fit is not this body. Looser than `max_rms_m`:
  /// the carved footprint is not the true outline (a voxel is 2.3 mm).
  double footprint_max_rms_m = 0.0025;
  /// LocateFootprint: a fit that explains fewer of the footprint's points
  /// (within 3 mm) is not where the body is (a block under a disk that hides
  /// it from the top matched 50 of 170, 23 mm off; one with a child on its
  /// top 340 of 342).
  double footprint_min_share = 0.5;
  /// LocateFootprint: the error of the carved footprint's place, added to
  /// the fit's own.
  double footprint_sigma_m = 0.001;
};

struct OutlineMotion {
  model::Motion2 motion;
  double rms_m = 0;         ///< point-to-point residual of the fit
  int points = 0;           ///< outline pixels of the body before the push
  int inliers = 0;          ///< of `points`, those within 3 mm of the outline after it
  double sigma_m = 0;       ///< standard deviation of a point moved by `motion`
  bool angle_known = true;  ///< false for a round outline: its turn cannot be seen
  int side_points = 0;      ///< of `points`, those from views from the side
  /// How far `motion` puts the farthest of the marks given from where it was
  /// seen (nullopt: none given).
  std::optional<double> mark_miss_m;
};

/// A body's outline in one image, within `region` grown by `margin_m`: the
/// returns on its vertical sides (between its base and top, `height_band_m`
/// away from both), and its top's edges: returns within the band of
/// `top_height_m` with a 4-neighbour lower by more than the band (a drop, not
/// an occlusion by something higher), one point per such neighbour, halfway
/// to it; from a view from the side (its axis more than about 18 degrees off
/// the vertical) only the sides. World x, y.
std::vector<Eigen::Vector2d> OutlinePoints(const RangeImage& image, const Polygon2& region,
                                           double margin_m, double base_height_m,
                                           double top_height_m, const OutlineOptions& options = {});

/// The motion of the body with footprint `footprint` (in `before`), standing
/// on `base_height_m` with its top at `top_height_m`, between the two images. `round`: the
/// footprint is a disk, whose outline does not show a turn; the motion then has no rotation.
/// `neighbours`: the footprints before the push of the bodies beside it (on
/// the same base), whose sides would otherwise pass for its own after the
/// push. Where it moved into a neighbour's old place (shoving it along), the
/// fit has fewer points there, not wrong ones. `marks`: where the body's
/// marks were seen before and after the push (world x, y), too few for a
/// motion of their own: of the fits that explain the outline, one that puts
/// them where they were seen is taken over one that does not (an outline
/// half hidden under a child fits a small turn about as well as a quarter
/// turn), where it has at least half as many outline points within 3 mm as that one
/// (`mark_fit_inlier_share`); where none does, the fit stands and `mark_miss_m` says by how much
/// it misses them (a lone mark may have been taken for another). `starts`:
/// motions the body may have made (a carrier may have gone with the child
/// pushed on it), where the fit starts too, besides none and the outlines'
/// shift at turns 15 degrees apart.
Result<OutlineMotion> TrackOutline(
    const RangeImage& before, const RangeImage& after, const Polygon2& footprint,
    double base_height_m, double top_height_m, bool round, const OutlineOptions& options = {},
    const std::vector<Polygon2>& neighbours = {},
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& marks = {},
    const std::vector<model::Motion2>& starts = {});

/// One view's two range images, before and after the push, from the same pose.
struct OutlineView {
  const RangeImage* before = nullptr;
  const RangeImage* after = nullptr;
};

/// The same, from several views at once: their outline points are pooled
/// (a view from the side sees the vertical sides of a carrier whose top its
/// child covers, which the top view sees only as a thin ring).
Result<OutlineMotion> TrackOutline(
    const std::vector<OutlineView>& views, const Polygon2& footprint, double base_height_m,
    double top_height_m, bool round, const OutlineOptions& options = {},
    const std::vector<Polygon2>& neighbours = {},
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& marks = {},
    const std::vector<model::Motion2>& starts = {});

/// Where the body with footprint `footprint` (as the model has it, before
/// the push) is in `after`, a range image from the top taken after the push,
/// when none was taken before it: the footprint's edges are fitted to the
/// outline in the image as TrackOutline fits one image's outline to the
/// other's. Coarser than that, since the carved footprint is not the outline
/// the sensor sees: its error (`footprint_sigma_m`) is in `sigma_m`.
/// Arguments as for TrackOutline.
Result<OutlineMotion> LocateFootprint(
    const RangeImage& after, const Polygon2& footprint, double base_height_m, double top_height_m,
    bool round, const OutlineOptions& options = {}, const std::vector<Polygon2>& neighbours = {},
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& marks = {},
    const std::vector<model::Motion2>& starts = {});

}  // namespace hv::track
