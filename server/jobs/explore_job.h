#pragma once
// The explore job (paper section 5, experiments 6.1 and 6.2): scan, then
// push each object and watch its marks until every support arc is settled or
// the push budget is spent. Each push: plan (learn::PlanPush), push while the
// camera films (devices), track the marks (track::TrackMarks), fit each
// object's motion and its motion relative to its parent (motion::FitRobust,
// or formula (1) for the paper baseline), split what moved as two bodies,
// move the graph's geometry, and classify the pushed arc from all its pushes.
// The same code serves `hvd --once explore` and the daemon.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "server/jobs/scan_job.h"
#include "solver/learn/classify.h"
#include "solver/learn/model_update.h"
#include "solver/learn/push_planner.h"
#include "solver/track/mark_tracker.h"

namespace hv::jobs {

enum class Estimator {
  kModelSelection,  ///< Ceres fits and BIC model choice with the measured noise (default)
  kPaper,           ///< formula (1) and the paper's 5 mm thresholds
};

struct ExploreJobOptions {
  ScanJobOptions scan;
  learn::PlannerOptions planner;
  learn::ClassifyOptions classify;  ///< sigma_m is replaced by the measured noise
  track::TrackOptions track;
  Estimator estimator = Estimator::kModelSelection;
  int push_budget_per_object = 5;
  double frame_interval_s = 0.2;   ///< camera frames while the finger moves (4 mm of finger)
  double push_travel_m = 0.04;     ///< finger travel after contact: far enough to meet most bounds
  double bounded_travel_m = 0.05;  ///< pushes that look for a bounded object's limits
  double push_speed_m_s = 0.02;
  double max_force_n = 19.6;      ///< the paper's 19.6 N (it wrote "kg")
  double assumed_friction = 0.4;  ///< turns friction x weight into a mass estimate
  double min_sigma_m = 3e-5;      ///< the noise floor: mapping and model error besides pixel noise
  double neighbour_contact_m = 0.003;  ///< a stop this close to a neighbour is the neighbour's
  /// A stack the scan saw as one object (a top as wide as what it stands
  /// on, so that no step showed): once a push has moved a floor object's
  /// marks this far from where the scan saw it, a top range image shows
  /// whether it left a lower layer there (0: never looked for).
  double look_under_after_m = 0.010;
  /// The marks one object carries (hv-scene/1's automatic marks: 4). A node
  /// with two or more beyond that (not counting marks near another object)
  /// may be two flush objects the scan merged: a push that it stood still
  /// under does not settle it alone (0: never suspected).
  int marks_per_object = 4;
  /// A body followed by its outline (no marks, or a carrier whose marks its
  /// child may hide) is also seen from the side before and after the push,
  /// and both views' outlines are fitted at once.
  bool side_view_outline = true;
  learn::LeftBehindOptions left_behind;
  bool IsValid(std::string* why) const;
};

/// One push as it happened (for logs, pictures and benchmarks).
struct PushLog {
  std::string object;
  learn::PushPlan plan;
  devices::PushRecord record;
  std::vector<CameraFrame> frames;  ///< kept only when ExploreJobOptions asks (see RunExplore)
  std::vector<track::Body> bodies;  ///< what was tracked
  track::TrackResult tracks;        ///< aligned with `bodies`
  std::vector<Eigen::Vector2d> centroids;             ///< of `bodies` before the push, world
  std::vector<std::optional<model::Motion2>> fitted;  ///< of `bodies` over the push, world
  std::string outcome;                                ///< what the push showed, one line
  /// The range images taken for it, in order: "top before", "side before",
  /// "top after", "side after" (none where its marks were enough; the side
  /// after it only for an outline fit that used it).
  std::vector<std::string> range_images;
};

/// Where the wall time went (for the benchmark).
struct ExploreTimings {
  double scan_s = 0, plan_s = 0, camera_s = 0, push_s = 0, track_s = 0, learn_s = 0;
  double look_under_s = 0;  ///< top range images and their search for a layer left behind
};

struct ExploreOutput {
  model::Model model;
  scan::ScanOutput scan;
  std::vector<PushLog> pushes;
  /// Pushes the manipulator could not make (a fault, or a finger that
  /// touched nothing); not in `pushes`, which holds those that were made.
  int failed_pushes = 0;
  int looks_under = 0;        ///< pushes after which a layer left behind was looked for
  int layers_found = 0;       ///< of those, the ones that split a node in two layers
  double mark_sigma_m = 0.0;  ///< measured noise of one mark coordinate
  ExploreTimings timings;
};

/// A push as a person asks for it (hvctl push): any of these given replaces
/// what the planner would choose.
struct ManualPush {
  std::optional<Eigen::Vector3d> start;      ///< finger start, outside every object
  std::optional<Eigen::Vector2d> direction;  ///< horizontal
  std::optional<double> travel_m;            ///< finger travel after contact
};

/// An exploration in progress: the model and what every push taught so far.
/// RunExplore drives one to its end; the daemon keeps one per scene, so that
/// single pushes on request add to what was learned.
class Exploration {
 public:
  Exploration(Devices devices, scan::ScanOutput scan, const ExploreJobOptions& options = {});
  ~Exploration();
  Exploration(const Exploration&) = delete;
  Exploration& operator=(const Exploration&) = delete;

  /// The object whose support arc the planner would push next; empty when
  /// every arc is settled or out of budget.
  std::string Next();
  /// One push on `object` (planned, or as `manual` says) and all it showed.
  /// Fails with the reason: an unknown object, no possible push, a device.
  Result<model::Model> Push(const std::string& object, const std::optional<ManualPush>& manual,
                            const Progress& progress = nullptr);
  /// The model now: unsettled arcs unknown with their reasons, `complete` set.
  model::Model Model() const;
  const ExploreOutput& output() const;

  struct Impl;

 private:
  friend Result<ExploreOutput> RunExplore(Devices, const std::string&, const ExploreJobOptions&,
                                          const Progress&, bool,
                                          const std::function<void(const model::Model&)>&);
  std::unique_ptr<Impl> impl_;
};

/// One picture per push (DIR/push-NN-OBJECT.png; needs the frames kept).
/// Returns the files written. @throws std::runtime_error when one cannot be.
std::vector<std::string> WritePushPictures(const ExploreOutput& out, const std::string& dir);

/// `keep_frames`: keep every push's camera frames in the log (for pictures).
/// `on_model`: called with the model after every push (the daemon publishes it).
Result<ExploreOutput> RunExplore(
    Devices devices, const std::string& scene_name, const ExploreJobOptions& options = {},
    const Progress& progress = nullptr, bool keep_frames = false,
    const std::function<void(const model::Model&)>& on_model = nullptr);

}  // namespace hv::jobs
