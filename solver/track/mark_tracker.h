#pragma once
// Tracking the marks of every object through the camera frames of a push
// (the paper's section 5.3 and Fig. 10). Each frame's marks are found with
// OpenCV (observe::DetectMarks), put on the plane of each object's top, and
// matched to where each object's marks are predicted to be (constant-velocity
// rigid motion from the frames before). An object none of whose marks fall
// in the gate (the jump when the finger starts it) is found again by the
// shift of its whole mark pattern that most detections agree with. A mark may
// vanish under the finger or be lost for good: it is then simply absent, and
// an object with fewer than two marks in a frame coasts on its prediction.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/sensor_data.h"
#include "solver/model/model.h"
#include "solver/motion/rigid_fit.h"
#include "solver/observe/marks.h"

namespace hv::track {

/// What is tracked: an object and its marks as last observed.
struct Body {
  std::string id;
  double top_height_m = 0.0;
  motion::Points2 marks;  ///< world x, y
};

struct BodyTrack {
  std::string id;
  /// Per mark of the Body, in the first and the last frame (nullopt: not seen there).
  std::vector<std::optional<Eigen::Vector2d>> first, last;
  std::vector<model::Motion2> path;  ///< motion from the first frame, at every frame
  /// Per frame: fewer than two marks matched, so `path` there is a prediction.
  std::vector<bool> coasted;
  int frames_coasted = 0;  ///< frames with fewer than two matched marks
  /// Correspondences seen in both the first and the last frame.
  void Pairs(motion::Points2* before, motion::Points2* after) const;
};

struct TrackOptions {
  observe::MarkOptions marks;
  double first_gate_m = 0.004;  ///< a first-frame mark within this of a known mark is that mark
  double gate_m = 0.004;        ///< later frames: within this of the prediction
  double search_m = 0.02;       ///< a lost body's marks are searched for this far off
  /// and, still lost in the last frame, this much farther from where they
  /// were last seen (the finger's 5 cm check pushes; 0: not searched again)
  double last_frame_search_m = 0.04;
  bool IsValid(std::string* why) const;
};

struct TrackResult {
  std::vector<BodyTrack> bodies;  ///< in the order given
  int frames = 0;
};

/// @pre `frames` holds at least the frame before and the frame after the push.
TrackResult TrackMarks(const std::vector<CameraFrame>& frames, const std::vector<Body>& bodies,
                       const TrackOptions& options = {});

/// The turn of a body whose move is known but not its turn (a round outline
/// in range images shows where its centre went, not how far it turned),
/// from whichever of its marks `frame` shows: each lies on a circle about the
/// centre's new place, at its angle turned. The angle most marks agree on,
/// within `tolerance_m` of their place, wins, and among as many the smallest.
struct KnownCentreTurn {
  double theta = 0.0;
  int marks = 0;                  ///< marks that agree with it
  motion::Points2 before, after;  ///< the marks that agree: as known, and as seen (world)
};
/// `taken_px`: pixels of other bodies' marks in the frame, not this body's.
std::optional<KnownCentreTurn> TurnAboutKnownCentre(const CameraFrame& frame, const Body& body,
                                                    const Eigen::Vector2d& centre_before,
                                                    const Eigen::Vector2d& centre_after,
                                                    const std::vector<Eigen::Vector2d>& taken_px,
                                                    double tolerance_m, double max_turn_rad,
                                                    const TrackOptions& options = {});

/// A body's motion found afresh in one frame, for when its tracked marks no
/// longer keep their shape (a fast turn hopped a mark onto its neighbour's
/// place): every pair of its marks laid on every pair of detections as far
/// apart proposes a motion, and the one that puts most marks on detections,
/// each within `tolerance_m`, wins. Nothing where fewer than `min_marks`
/// agree, or where another motion puts as many on detections nearly as
/// closely (a pattern seen in part, or a square's corners, fit two ways).
struct PatternFit {
  model::Motion2 motion;          ///< from the body's marks (as known) to the frame
  int marks = 0;                  ///< marks on detections
  double rms_m = 0.0;             ///< how far they miss the motion
  motion::Points2 before, after;  ///< those marks: as known, and as seen (world)
};
/// `near`, `reach_m`: where the body's marks can be now (world). `taken_px`:
/// pixels of other bodies' marks in the frame.
std::optional<PatternFit> FindPattern(const CameraFrame& frame, const Body& body,
                                      const Eigen::Vector2d& near, double reach_m,
                                      const std::vector<Eigen::Vector2d>& taken_px,
                                      double tolerance_m, int min_marks,
                                      const TrackOptions& options = {});

/// Noise of one mark position component, from two frames of a still scene:
/// sqrt(mean squared displacement / 4) over the marks matched in both, less
/// those farther than a few sigma from where they were (a wrong match, a body
/// still settling), sigma first taken from the median displacement; nullopt
/// when fewer than three marks matched.
std::optional<double> MarkNoiseFromStillFrames(const CameraFrame& a, const CameraFrame& b,
                                               const std::vector<Body>& bodies,
                                               const TrackOptions& options = {});

}  // namespace hv::track
