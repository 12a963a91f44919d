#include "server/jobs/explore_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <deque>
#include <map>
#include <set>
#include <sstream>

#include "solver/core/format_error.h"
#include "solver/decompose/decompose.h"
#include "solver/learn/model_update.h"
#include "solver/model/model_json.h"
#include "solver/motion/rigid_fit.h"
#include "solver/observe/viewpoints.h"
#include "solver/track/outline_tracker.h"
#include "solver/track/push_picture.h"

namespace hv::jobs {
namespace {

using model::Motion2;

struct ArcState {
  std::vector<learn::PushObservation> observations;  // in the parent's scan-time frame
  int pushes = 0;
  learn::Verdict verdict;
  std::string failure;  // why the last push told nothing, if it did not
  bool given_up = false;
  int failed_pushes = 0;  // pushes the manipulator could not make, or that only grazed
  // After a failed push, the retry goes this way through the centroid: an
  // edge contact on a carved footprint may lie outside the real object.
  std::optional<Eigen::Vector2d> retry_through_centroid;
  std::string bounded_by;  // a neighbour that stopped it where its bound would be
  // A stop blamed on a neighbour that went along with it, pushed ahead: if
  // that neighbour proves free, nothing of its own held it, and the stop was
  // this body's (see kPushedAheadM).
  struct PushedAhead {
    std::size_t observation;  // index in `observations`
    std::string neighbour;
    double went_m;  // how far the neighbour went
    // The stop as seen, before it was put on the neighbour.
    double end_speed_ratio;
    std::optional<double> end_heading_rad;
  };
  std::vector<PushedAhead> pushed_ahead;
  // The last push saw none of the carrier's marks: the next one films the
  // carrier's outline too, as for marks at risk.
  bool carrier_marks_lost = false;
};

// printf-style, checked by the compiler against its arguments.
__attribute__((format(printf, 1, 2))) std::string Fmt(const char* f, ...) {
  char buf[160];
  va_list args;
  va_start(args, f);
  std::vsnprintf(buf, sizeof buf, f, args);
  va_end(args);
  return buf;
}

// Support arcs, carriers before what they carry.
std::vector<std::string> SupportOrder(const model::Model& m) {
  std::vector<std::string> order;
  std::deque<std::string> q{model::kFloorId};
  while (!q.empty()) {
    const std::string p = q.front();
    q.pop_front();
    for (const auto& a : m.arcs) {
      if (a.kind == model::ArcKind::kSupport && a.parent == p) {
        order.push_back(a.child);
        q.push_back(a.child);
      }
    }
  }
  return order;
}

model::Arc* SupportArc(model::Model* m, const std::string& child) {
  for (auto& a : m->arcs)
    if (a.kind == model::ArcKind::kSupport && a.child == child) return &a;
  return nullptr;
}

// How far `motion` misses marks seen `before` and `after` it (rms), and the
// farthest any of them went.
struct Miss {
  double rms_m = 0, moved_m = 0;
};
Miss MissOf(const Motion2& motion, const motion::Points2& before, const motion::Points2& after) {
  Miss x;
  double sq = 0;
  for (std::size_t k = 0; k < before.size(); ++k) {
    sq += (motion::Apply(motion, before[k]) - after[k]).squaredNorm();
    x.moved_m = std::max(x.moved_m, (after[k] - before[k]).norm());
  }
  x.rms_m = before.empty() ? 0.0 : std::sqrt(sq / before.size());
  return x;
}

model::Node* NodeOf(model::Model* m, const std::string& id) {
  for (auto& n : m->nodes)
    if (n.id == id) return &n;
  return nullptr;
}

Eigen::Vector2d Rotate(double theta, const Eigen::Vector2d& v) {
  return Eigen::Rotation2Dd(theta) * v;
}

// The finger's force at every sample in contact, in time order.
std::vector<double> ContactForces(const devices::PushRecord& r) {
  std::vector<double> f;
  for (const auto& s : r.path)
    if (s.force_n > 0) f.push_back(s.force_n);
  return f;
}

// The finger force while it slid the object: the median over the middle half of the contact.
std::optional<double> SlidingForce(const devices::PushRecord& r) {
  const std::vector<double> f = ContactForces(r);
  if (f.size() < 20) return std::nullopt;
  std::vector<double> mid(f.begin() + f.size() / 4, f.begin() + 3 * f.size() / 4);
  std::nth_element(mid.begin(), mid.begin() + mid.size() / 2, mid.end());
  return mid[mid.size() / 2];
}

// Friction x weight from the work the finger did against how far the body's
// footprint slid: quasi-statically all of the work goes into friction, and
// with the pressure spread evenly under the footprint the friction dissipates
// mu m g times the mean path length of its points. Unlike the force alone
// this holds when the push also turns the body (a push at the greatest moment
// needs less force than a slide: the force alone reads 0.5 to 0.8 of mu m g).
std::optional<double> FrictionFromWork(const devices::PushRecord& r, const track::BodyTrack& body,
                                       const Polygon2& footprint) {
  double work = 0.0;
  for (std::size_t k = 1; k < r.path.size(); ++k)
    work += r.path[k - 1].force_n * (r.path[k].finger - r.path[k - 1].finger).head<2>().norm();
  if (footprint.size() < 3 || body.path.size() < 3 || !(work > 0)) return std::nullopt;
  const Polygon2 samples = GridPointsInside(footprint, 8);
  double travelled = 0.0;
  for (const Eigen::Vector2d& x : samples) {
    // Every second frame: the mark noise adds less to a path than it does
    // frame by frame.
    Eigen::Vector2d at = motion::Apply(body.path.front(), x);
    for (std::size_t f = 2; f < body.path.size(); f += 2) {
      const Eigen::Vector2d next = motion::Apply(body.path[f], x);
      travelled += (next - at).norm();
      at = next;
    }
  }
  if (samples.empty()) return std::nullopt;
  const double mean_path = travelled / samples.size();
  if (mean_path < 0.005) return std::nullopt;  // too little slide to tell
  return work / mean_path;
}

// A neighbour ahead that went this far with a body the force limit then
// stopped was pushed along, not met as a wall: a free one holds nothing back,
// and the stop was the body's own (seeds 1-120 and 481-600 at 1x: 5 bounded
// bodies pushed a free neighbour 4.5 to 21 mm to their stop and were called
// free at 0.85; neighbours that truly stopped a free body were rails, axes,
// fixed or bounded ones).
constexpr double kPushedAheadM = 0.003;
// A mark this near another object's footprint may be that object's.
constexpr double kMarkNearOtherM = 0.005;
// A neighbour whose marks moved less than this over a push was not pushed.
constexpr double kStillNeighbourM = 0.0005;
constexpr double kStillNeighbourRad = 0.01;
// Two objects whose heights overlap by less than this cannot push each other
// (the carving's height steps are a few millimetres).
constexpr double kHeightOverlapM = 0.003;
// A child's marks stand for its carrier's motion only where they agree with
// the carrier's outline this well (or three of the outline's sigmas).
constexpr double kRiderAgreesM = 0.001;
// A round outline that moved no more than this shows no slide.
constexpr double kRiderOutlineStillM = 0.003;
// A child that turned by at least this about a point this near its carrier's
// known axis turned with the carrier.
constexpr double kRiderMinTurnRad = 0.01;
constexpr double kRiderPivotM = 0.002;

// A round outline's turn from its marks: each within this (or three of the
// outline's sigmas) of where the turn puts it, the turn at most this.
constexpr double kTurnByMarksM = 0.001;
constexpr double kTurnByMarksMaxRad = M_PI / 3;

// A round carrier's outline centre that went at least this far, within this
// (or three of the outline's sigmas) of where its turning child's motion takes
// it, moved with the child.
constexpr double kMovedAsOneFarM = 0.003;
constexpr double kMovedAsOneM = 0.001;

// Below this the direction a centroid went is the marks' noise.
constexpr double kMinHeadingMotionM = 0.0003;

// The motion of a pushed body over the last stretch of the contact.
struct EndOfContact {
  double speed_ratio = 1.0;  ///< centroid speed over the finger's
  double turn_per_m = 0.0;   ///< radians turned per metre of finger travel
  /// The cosine between the finger's way and the line from the finger to the
  /// centroid at the end (world); nullopt: the finger did not move.
  std::optional<double> contact_cos;
  /// The angle between the centroid's way over the same stretch and the
  /// finger's, [0, pi]; nullopt: either barely moved.
  std::optional<double> heading_rad;
  /// How far the centroid was from the finger's line at the end (world):
  /// the arm a push meant to pass through it ended with.
  std::optional<double> arm_m;
};

// How fast the body's centroid (tracked through the frames) moved against the
// finger over the last `window_m` (or more) of finger travel before the
// contact ended: a free object keeps up with the finger to the end, a bounded
// one at its stop only turns. (Earlier stretches do not count: a free object
// pushed near a corner first turns about a point near its centroid.) Relative
// to its carrier when the carrier was tracked: a bounded object at its stop
// drags a free carrier along, and only relative to it does it stand still.
// Its turn over the same stretch tells a free body's turning away from a
// bound's hold (ClassifyOptions::free_turn_radius_ratio).
std::optional<EndOfContact> MeasureEndOfContact(const devices::PushRecord& r,
                                                const std::vector<CameraFrame>& frames,
                                                const track::BodyTrack& body,
                                                const track::BodyTrack* carrier,
                                                const Eigen::Vector2d& centroid, double speed,
                                                double window_m = 0.01) {
  double t0 = -1, t1 = -1;
  Eigen::Vector2d touched_at = Eigen::Vector2d::Zero();  // the finger, at first contact
  for (const auto& s : r.path) {
    if (s.force_n <= 0) continue;
    if (t0 < 0) t0 = s.t_s, touched_at = s.finger.head<2>();
    t1 = s.t_s;
  }
  if (t0 < 0 || body.path.size() != frames.size()) return std::nullopt;
  if (carrier && carrier->path.size() != frames.size()) carrier = nullptr;
  auto relative = [&](int f) {
    return carrier ? motion::Compose(motion::Inverse(carrier->path[f]), body.path[f])
                   : body.path[f];
  };
  int b = -1;  // the last frame in contact
  for (std::size_t f = 0; f < frames.size(); ++f)
    if (frames[f].t_s <= t1) b = static_cast<int>(f);
  // A frame the body or its carrier coasted through shows a prediction, not
  // where it was (random-96 under occluded marks: a free box lost for the
  // whole check push, its path held still by a prediction that had never
  // seen it move, ended at 0% of the finger's speed and was bounded at 1.00).
  auto coasted = [&](int f) {
    return (f < static_cast<int>(body.coasted.size()) && body.coasted[f]) ||
           (carrier && f < static_cast<int>(carrier->coasted.size()) && carrier->coasted[f]);
  };
  if (b < 0 || coasted(b)) return std::nullopt;
  for (int a = b - 1; a >= 0 && frames[a].t_s >= t0; --a) {
    if (coasted(a)) return std::nullopt;
    const double finger = speed * (frames[b].t_s - frames[a].t_s);
    if (finger < window_m) continue;
    const Motion2 mb = relative(b), ma = relative(a);
    EndOfContact e;
    e.speed_ratio = (motion::Apply(mb, centroid) - motion::Apply(ma, centroid)).norm() / finger;
    e.turn_per_m = std::abs(std::remainder(mb.theta - ma.theta, 2 * M_PI)) / finger;
    // Where the finger then pushed: a free disk's centroid follows the normal
    // at the contact, the line from the finger's centre to the disk's.
    Eigen::Vector2d last = touched_at;
    for (const auto& sm : r.path)
      if (sm.force_n > 0 && sm.t_s <= frames[b].t_s) last = sm.finger.head<2>();
    const Eigen::Vector2d way = last - touched_at;
    const Eigen::Vector2d normal = motion::Apply(body.path[b], centroid) - last;
    if (way.norm() > 0 && normal.norm() > 0) {
      const Eigen::Vector2d w = way.normalized();
      e.contact_cos = w.dot(normal.normalized());
      e.arm_m = std::abs(w.x() * normal.y() - w.y() * normal.x());
    }
    const Eigen::Vector2d went = motion::Apply(mb, centroid) - motion::Apply(ma, centroid);
    if (went.norm() > kMinHeadingMotionM && way.norm() > 0)
      e.heading_rad = std::acos(std::clamp(went.normalized().dot(way.normalized()), -1.0, 1.0));
    return e;
  }
  return std::nullopt;
}

// How far the point a body turned about wandered over a push: the fixed
// point of its motion from the first frame, at each frame that had turned by
// `min_turn` (a smaller turn's fixed point is noise over the angle), against
// the last. nullopt with fewer than two such frames, or a track that coasted.
std::optional<double> PivotDrift(const track::BodyTrack& body, double min_turn = 0.1) {
  if (body.frames_coasted > 0) return std::nullopt;
  std::vector<Eigen::Vector2d> pivots;
  for (const Motion2& m : body.path)
    if (std::abs(m.theta) >= min_turn) pivots.push_back(*motion::FixedPoint(m));
  if (pivots.size() < 2) return std::nullopt;
  double drift = 0;
  for (const auto& c : pivots) drift = std::max(drift, (c - pivots.back()).norm());
  return drift;
}

// The error a motion fit with covariance `c` of (theta, tx, ty) puts on the
// points it carries: per component, the largest over `points`.
double CarriedSigma(const Eigen::Matrix3d& c, const motion::Points2& points) {
  double worst = 0;
  for (const Eigen::Vector2d& p : points) {
    Eigen::Matrix<double, 2, 3> j;  // d(R p + t) / d(theta, tx, ty) at no turn
    j << -p.y(), 1, 0, p.x(), 0, 1;
    worst = std::max(worst, (j * c * j.transpose()).trace() / 2);
  }
  return std::sqrt(std::max(0.0, worst));
}

// A check pushed the same way as the slide it checks must go at least this
// far to tell a bound's stop from a graze, even where the bound's reach left
// is less.
constexpr double kMinCheckAheadM = 0.005;
// A check whose room covers less than this share of where a bound along it
// may lie is not made.
constexpr double kCheckCoverShare = 0.5;
// A carrier's mark nearer than this to its child's footprint may be covered
// by the child when it moves (or by the finger that pushes it).
constexpr double kMarksClearOfChildM = 0.010;
// How much farther than its pushed child a carrier's outline may seem to
// move (the two fits' errors) before it is not believed.
constexpr double kCarrierOutrunsChildM = 0.003;
// Marks of a body with three or fewer that miss their rigid fit by more than
// this, or this share of how far they moved, were matched to the wrong
// detections on the way; the frame after the push is searched for the pattern
// again, each mark within the tolerance, as far from where the body was as
// the finger went, plus its marks' reach and the margin.
constexpr double kMisTrackedM = 0.0005;
constexpr double kMisTrackedShare = 0.01;
constexpr double kPatternTolM = 0.001;
constexpr double kPatternMarginM = 0.01;
// How far a motion may take a pinned body's pin (its axis centre's error,
// turned through a half turn, and a margin) and still keep it.
constexpr double kPinSlipM = 0.01;
// A mark given back to a neighbour lies on its carved top or this near its
// outline (the carving's error at an edge).
constexpr double kMarkOnTopM = 0.003;
// Two objects whose bases lie this near stand on the same base.
constexpr double kSameBaseM = 0.003;
// A body that went this far with a pushed one, as one rigid body to within
// the marks' noise or this share of how far it went, rode on it.
constexpr double kRideMinMoveM = 0.010;
constexpr double kRideShare = 0.005;
// A rail carrier's marks within this of a slide along its rail moved as a rail.
constexpr double kRailCarrierSpreadM = 0.001;
// A carrier that moved less than this since the scan stands where the scan saw
// it; of the returns where its child was, this share below its top show that
// it does not reach under the child.
constexpr double kStillCarrierM = 0.001;
constexpr double kStillCarrierRad = 0.01;
constexpr double kFloorUnderShare = 0.7;
// A neighbour whose centroid lies within this cosine of a push through the
// centroid is in its way.
constexpr double kNeighbourAheadCos = 0.5;
// A child whose corners lie this near its carrier's outline reaches it.
constexpr double kOnOutlineM = 0.003;
// A child whose footprint went farther than this from its carrier's is not on it.
constexpr double kOffCarrierM = 0.005;

// The outline tracker's options: its fits and how near a lone mark must fall
// to agree with one.
const track::OutlineOptions kOutline{};

// A mark that stayed this near where it was while its body's other marks
// went this far stayed with what it is on (seen at the edge of the body's
// top, half covered, its centre shifts by a millimetre or two as the body
// uncovers it).
constexpr double kLeftBehindM = 0.003;
constexpr double kLeftBehindFarM = 0.010;

// Of three marks or more, the one that stayed within kLeftBehindM of where it
// was while the others went kLeftBehindFarM or more as one rigid body (within
// kMisTrackedM, or kMisTrackedShare of how far they went), if there is one.
std::optional<std::size_t> LeftBehind(const motion::Points2& before, const motion::Points2& after) {
  for (std::size_t k = 0; k < before.size(); ++k) {
    if ((after[k] - before[k]).norm() > kLeftBehindM) continue;
    motion::Points2 b, a;
    for (std::size_t i = 0; i < before.size(); ++i)
      if (i != k) b.push_back(before[i]), a.push_back(after[i]);
    const auto f = motion::FitClosedForm(b, a);
    if (!f.ok()) continue;
    const auto [rms, moved] = MissOf(f.value->motion, b, a);
    if (moved >= kLeftBehindFarM && rms <= std::max(kMisTrackedM, kMisTrackedShare * moved))
      return k;
  }
  return std::nullopt;
}

// A push the force limit did not stop, after which the pushed body was within
// this of where it was and the finger's force never rose above this, did not
// load it: the finger passed by or slid off it. Anything held stops the finger
// at the force limit, and a body on a carrier that slid goes with it.
constexpr double kGrazeMoveM = 0.001;
constexpr double kGrazeForceN = 0.5;

// A push that moved a top less than this may not have uncovered anything
// new under it: no look under it then.
constexpr double kLookUnderPushM = 0.002;

// Whether `id` stayed still, by two top range images: a flat top that
// slides keeps its depth, so what tells is its outline, where the top meets
// what is around it. Around its footprint (5 mm out), away from what stands
// on it, at most 3 returns may change by more than 2 mm (noise is 0.3 mm);
// and at least 20 of its own returns (above its base) must be there to judge.
constexpr double kOwnReturnAboveBaseM = 0.003;

bool StayedStill(const RangeImage& before, const RangeImage& after, const model::Model& m,
                 const std::string& id) {
  const model::Node* n = m.FindNode(id);
  if (!n || n->footprint.size() < 3 || before.depth_m.size() != after.depth_m.size()) return false;
  std::vector<const Polygon2*> children;
  for (const auto& a : m.arcs)
    if (a.kind == model::ArcKind::kSupport && a.parent == id)
      if (const model::Node* c = m.FindNode(a.child)) children.push_back(&c->footprint);
  // Only its own returns (above its base) show where it is: the floor beside
  // it changes only within a slide of its edge, which may be right under the
  // child (random-32: a carrier as wide as its child slid along its rail
  // under it, and the floor around them said "still").
  int seen = 0, changed = 0;
  const int w = before.intrinsics.width, h = before.intrinsics.height;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!before.HasReturn(u, v)) continue;
      const Eigen::Vector3d q = before.WorldPoint(u, v);
      const Eigen::Vector2d p = q.head<2>();
      if (!PolygonContains(n->footprint, p) &&
          decompose::ConvexDistance(n->footprint, Polygon2{p}) > 0.005)
        continue;
      bool near_child = false;
      for (const Polygon2* c : children)
        near_child = near_child || PolygonContains(*c, p) ||
                     decompose::ConvexDistance(*c, Polygon2{p}) < 0.008;
      if (near_child) continue;
      seen += q.z() > n->bbox_min.z() + kOwnReturnAboveBaseM;
      changed += !after.HasReturn(u, v) || std::abs(after.At(u, v) - before.At(u, v)) > 0.002f;
    }
  }
  return seen >= 20 && changed <= 3;
}

// Adds the wall time of its scope to `*into`.
class Stopwatch {
 public:
  explicit Stopwatch(double* into) : into_(into), start_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() {
    *into_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  double* into_;
  std::chrono::steady_clock::time_point start_;
};

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

bool ExploreJobOptions::IsValid(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  std::string w;
  if (!scan.scan.IsValid(&w)) return bad("scan: " + w);
  if (!planner.IsValid(&w)) return bad("planner: " + w);
  if (!classify.IsValid(&w)) return bad("classify: " + w);
  if (!track.IsValid(&w)) return bad("track: " + w);
  if (push_budget_per_object < 1) return bad("push_budget_per_object must be >= 1");
  if (!(frame_interval_s > 0)) return bad("frame_interval_s must be > 0");
  if (!(push_travel_m > 0) || !(bounded_travel_m > 0)) return bad("push travels must be > 0");
  if (!(push_speed_m_s > 0) || !(max_force_n > 0)) return bad("push speed and force must be > 0");
  if (!(assumed_friction > 0)) return bad("assumed_friction must be > 0");
  if (!(min_sigma_m > 0)) return bad("min_sigma_m must be > 0");
  if (!(look_under_after_m >= 0)) return bad("look_under_after_m must be >= 0");
  if (marks_per_object < 0) return bad("marks_per_object must be >= 0");
  if (!left_behind.IsValid(&w)) return bad(w);
  return true;
}

struct Exploration::Impl {
  Devices d;
  ExploreJobOptions o;
  ExploreOutput out;
  std::map<std::string, ArcState> state;
  std::map<std::string, Motion2> since_scan;  // each node's world motion since the scan
  std::vector<double> noise;                  // mark noise estimates from still frame pairs
  std::optional<CameraFrame> still;           // the last frame of the scene at rest
  bool paper = false;
  bool keep_frames = false;
  int total_pushes = 0;
  double reported = 0;  // progress never goes back, though the arcs to settle may grow
  Progress progress;

  Impl(Devices devices, const ExploreJobOptions& options) : d(devices), o(options) {
    paper = o.estimator == Estimator::kPaper;
  }
  void report(double f, const std::string& stage) {
    reported = std::max(reported, f);
    if (progress) progress(reported, stage);
  }
  std::vector<track::Body> bodies_of() const {
    std::vector<track::Body> bodies;
    for (const auto& n : out.model.nodes) {
      if (n.kind != model::NodeKind::kObject || n.markers.empty()) continue;
      track::Body b{n.id, n.top_height, {}};
      for (const auto& mk : n.markers) b.marks.push_back(mk.head<2>());
      bodies.push_back(b);
    }
    return bodies;
  }
  // The direction of `id`'s rail, where its arc is settled as a rail on the floor.
  std::optional<Eigen::Vector2d> RailOnTheFloor(const std::string& id) const {
    const auto st = state.find(id);
    const model::Arc* arc = out.model.SupportOf(id);
    if (st == state.end() || !st->second.verdict.settled ||
        st->second.verdict.constraint.type != ConstraintType::kRail || !arc ||
        arc->parent != model::kFloorId)
      return std::nullopt;
    return st->second.verdict.constraint.direction.normalized();
  }
  double sigma_mark() const { return noise.empty() ? o.min_sigma_m : Median(noise); }
  Result<motion::MotionFit> fit(const motion::Points2& b, const motion::Points2& a) const {
    const double s = std::sqrt(2 * sigma_mark() * sigma_mark() + o.min_sigma_m * o.min_sigma_m);
    if (paper && b.size() >= 3) return motion::FitFormula1(b, a);
    if (paper) return motion::FitClosedForm(b, a);
    motion::RobustFitOptions ro;
    ro.sigma_m = s;
    auto f = motion::FitRobust(b, a, ro);
    // Two marks whose distance changed: one's track was taken over by
    // another body's mark passing over it (random-40 at 3x: a fixed
    // carrier's two marks, 0.85 mm rms, seemed to turn 13 deg under its
    // sliding child), and nothing tells which. (With more marks the robust
    // fit follows the ones that agree, and a bystander's rough motion still
    // keeps its marks' predictions near enough to track them next time.)
    if (f.ok() && b.size() == 2 && f.value->used < 2)
      return Result<motion::MotionFit>::Fail(
          Fmt("its 2 marks did not move as one rigid body (%.2f mm rms)",
              f.value->motion.rms_residual_m.value_or(0) * 1e3));
    return f;
  }
  std::string NextTarget() {
    // Carriers first, an unsettled arc with budget left.
    for (const auto& id : SupportOrder(out.model)) {
      ArcState& st = state[id];
      if (st.verdict.settled || st.given_up || st.pushes >= o.push_budget_per_object) continue;
      if (st.verdict.constraint.type == ConstraintType::kBounded && st.pushes >= 3) continue;
      return id;
    }
    return "";
  }
  /// One push on `target`; what it showed goes into the model and the arc's
  /// state (a failure into the state's `failure`).
  void PushOnce(const std::string& target, const std::optional<ManualPush>& manual) {
    model::Model& m = out.model;
    ExploreTimings& timing = out.timings;
    ArcState& st = state[target];
    model::Arc* arc = SupportArc(&m, target);
    const model::Node* target_node = m.FindNode(target);
    // Without two marks in view (a top covered by what it carries), the
    // camera cannot follow it: the outline of its top in range images does.
    const bool target_unmarked = target_node && target_node->markers.size() < 2;
    // Two marks have no spare: one lost under the finger (or hidden by a
    // fault) leaves no motion, and the node stays where it was. A top range
    // image before the push lets its outline stand in then.
    const bool target_marks_spare_none = target_node && target_node->markers.size() == 2;
    const std::string parent = arc->parent;
    const Motion2 parent_since = since_scan[parent];

    learn::PushIntent intent;
    intent.travel_m = o.push_travel_m;
    // Directions tried so far, as they point now that the parent may have turned.
    for (const auto& ob : st.observations)
      intent.avoid.push_back(Rotate(parent_since.theta, ob.direction));
    if (st.verdict.next == learn::NextPush::kAlongRail) {
      intent.kind = learn::PushIntent::Kind::kThroughCentroid;
      intent.direction = Rotate(parent_since.theta, st.verdict.next_direction);
    } else if (st.verdict.next == learn::NextPush::kBoundedSide) {
      intent.kind = learn::PushIntent::Kind::kThroughCentroid;
      intent.direction = Rotate(parent_since.theta, st.verdict.next_direction);
      intent.travel_m = o.bounded_travel_m;
    } else if (!intent.avoid.empty()) {
      intent.kind = learn::PushIntent::Kind::kNewDirection;
      // A node that may be two objects, held still where the finger met it:
      // the other part is met next (random-576: a fixed box merged with a
      // free one flush beside it, pushed twice at the fixed end).
      const model::Arc* sa = m.SupportOf(target);
      if (st.verdict.next == learn::NextPush::kOtherDirection && sa && !sa->pushes.empty() &&
          MayBeTwo(target_node))
        intent.far_from = sa->pushes.back().point.head<2>();  // (it stood still since)
    }
    if (st.retry_through_centroid) {
      intent.kind = learn::PushIntent::Kind::kThroughCentroid;
      intent.direction = *st.retry_through_centroid;
    }
    if (manual && manual->travel_m) intent.travel_m = *manual->travel_m;
    if (manual && manual->direction && !manual->start) {
      intent.kind = learn::PushIntent::Kind::kThroughCentroid;
      intent.direction = manual->direction->normalized();
    }
    std::optional<Stopwatch> plan_watch(std::in_place, &timing.plan_s);
    auto plan = learn::PlanPush(m, target, intent, o.planner);
    // The intent turned by each of `turns` in order, planned: the first that
    // can be reached replaces `plan`, or with `most_room`, each that has more
    // travel than it.
    auto plan_turned = [&](const std::vector<double>& turns, bool most_room) {
      for (double turn : turns) {
        learn::PushIntent turned = intent;
        turned.direction = Rotate(turn, intent.direction);
        auto alternative = learn::PlanPush(m, target, turned, o.planner);
        if (!alternative.ok() || (most_room && alternative.value->travel_m <= plan.value->travel_m))
          continue;
        plan = std::move(alternative);
        if (!most_room) return;
      }
    };
    // A push through the centroid along a rail, a bound or a doubted slowdown
    // may be out of reach (a neighbour on the side the finger must come
    // from): one within 40 degrees of it tests the same side (the classifier
    // pairs pushes within 45 degrees). Along a rail, the other way along it
    // comes before 40 degrees off it, which jams a rail (random-178 at 3x:
    // two pushes 40 degrees off each side of its rail, blocked at 1.5 mm,
    // and the rail called fixed).
    if (!plan.ok() && !manual && intent.kind == learn::PushIntent::Kind::kThroughCentroid) {
      const bool rail = st.verdict.next == learn::NextPush::kAlongRail;
      plan_turned(rail ? std::vector<double>{0.35, -0.35, M_PI, 0.7, -0.7}
                       : std::vector<double>{0.35, -0.35, 0.7, -0.7},
                  false);
    }
    plan_watch.reset();
    if (manual && manual->start) {
      // As asked: from this point, along the direction or towards the centroid.
      learn::PushPlan p;
      p.start = *manual->start;
      const model::Node* n = m.FindNode(target);
      const Eigen::Vector2d towards = n->centroid.head<2>() - p.start.head<2>();
      p.direction = manual->direction ? manual->direction->normalized() : towards.normalized();
      p.travel_m = intent.travel_m;
      p.contact = n->centroid.head<2>();
      plan = Result<learn::PushPlan>::Ok(p);
    }
    if (!plan.ok()) {
      st.given_up = true;
      st.failure = plan.error;
      return;
    }
    // A check back that its neighbours keep short of where a bound on the
    // far side may lie cannot exclude one; the same way again, a bound on
    // the near side stops it within what is left of a bound's reach. The
    // way that covers more of what it must is taken (random-445: a bounded
    // box that slowed at 8 mm out had 12.5 mm of room back, slid it all, and
    // was called free). Back is first: it finds both limits at once.
    std::string check_note;  // why a check went the same way as the slide it checks
    if (plan.ok() && !manual && st.verdict.next == learn::NextPush::kBoundedSide &&
        st.verdict.check_offset) {
      const Eigen::Vector2d way = st.verdict.next_direction;
      const double range = o.classify.bound_range_m;
      const double back_needs = learn::BoundReach(*st.verdict.check_offset, way, range);
      const double ahead_needs =
          std::max(learn::BoundReach(*st.verdict.check_offset, -way, range), kMinCheckAheadM);
      if (plan.value->travel_m < back_needs) {
        learn::PushIntent ahead = intent;
        ahead.direction = -intent.direction;
        auto again = learn::PlanPush(m, target, ahead, o.planner);
        if (again.ok() && again.value->travel_m / ahead_needs > plan.value->travel_m / back_needs) {
          check_note =
              Fmt("checked the same way again: back, %.1f mm of room fell short of the "
                  "%.1f mm a bound there may lie at, and ahead one lies within %.1f mm",
                  plan.value->travel_m * 1e3, back_needs * 1e3, ahead_needs * 1e3);
          plan = std::move(again);
        }
      }
    }
    // A check that its neighbours keep shorter than the range of a bound
    // may miss one. Across it a bound is as near: the way with the most room
    // checks it (the desk's brick, boxed in by its twin, has 12.5 mm back;
    // random-229's bounded child, on a small carrier, too). Where none covers
    // half of where a bound along it may lie, the check is not worth a push.
    // (Asked to cover the whole range, children on small carriers that slid
    // 7 to 11 mm went unchecked with 12.5 mm of room, where a bound on the
    // side they slid to lay within 16 mm: 6 of 9 were bounded, seeds 1-240
    // and 361-720 at 1x and 3x.)
    const bool short_check =
        st.verdict.stands_unchecked && !manual && plan.value->travel_m < o.classify.bound_range_m;
    if (short_check) plan_turned({M_PI / 2, -M_PI / 2}, true);
    // (The way with the most room may have the range after all.)
    if (short_check && plan.value->travel_m < o.classify.bound_range_m) {
      const Eigen::Vector2d way = Rotate(-parent_since.theta, plan.value->direction);
      const double reach =
          st.verdict.check_offset
              ? learn::BoundReach(*st.verdict.check_offset, way, o.classify.bound_range_m)
              : o.classify.bound_range_m;
      if (plan.value->travel_m < kCheckCoverShare * reach) {
        st.given_up = true;
        st.failure = Fmt("its neighbours leave room for only %.1f mm", plan.value->travel_m * 1e3);
        return;
      }
    }
    ++st.pushes;
    ++total_pushes;
    report(0.25 + 0.7 * std::min(1.0, total_pushes / (1.5 * state.size() + 1.0)),
           "push " + std::to_string(total_pushes) + ": " + target +
               Fmt(" along (%.2f, %.2f)", plan.value->direction.x(), plan.value->direction.y()));

    // A target or a parent without marks: the top range image before and
    // after the push shows whether it stayed still, and else how it moved.
    std::optional<RangeImage> top_before;
    const model::Node* parent_node = m.FindNode(parent);
    const bool parent_unmarked =
        parent != model::kFloorId && parent_node && parent_node->markers.size() < 2;
    // A carrier whose marks all lie at the child's edge (a child nearly as
    // wide as it) may lose them under the child as it moves: the range image
    // is the fallback then.
    bool parent_marks_at_risk = false;
    if (!parent_unmarked && parent != model::kFloorId && parent_node && target_node &&
        target_node->footprint.size() >= 3) {
      int clear = 0;
      for (const auto& mk : parent_node->markers)
        clear += !PolygonContains(target_node->footprint, mk.head<2>()) &&
                 decompose::ConvexDistance(target_node->footprint, Polygon2{mk.head<2>()}) >
                     kMarksClearOfChildM;
      parent_marks_at_risk = clear < 2 || st.carrier_marks_lost;
    }
    const Eigen::Isometry3d top_view = LookAt({0, 0, o.scan.top_view_height_m}, {0, 0, 0});
    const bool outline_needed =
        parent_unmarked || parent_marks_at_risk || target_unmarked || target_marks_spare_none;
    std::vector<std::string> range_images;  // what was taken, for the push's log
    std::string top_error = "the range sensor could not be moved to the top view";
    if (outline_needed && d.manipulator.MoveSensorTo(top_view).ok()) {
      auto img = d.range_sensor.Capture(top_view);
      if (img.ok()) {
        top_before = *img.value;
        range_images.push_back("top before");
      } else {
        top_error = img.error;
      }
    }
    // The body whose outline will stand in for its marks is seen from the
    // side too: the top view sees only the rim of a top its child covers.
    // The sensor goes back to the top view for the push and the image after it.
    std::string side_body;
    std::optional<Eigen::Isometry3d> side_view;
    std::optional<RangeImage> side_before;
    if (top_before && o.side_view_outline) {
      side_body = parent_unmarked || parent_marks_at_risk ? parent : target;
      if (const model::Node* n = m.FindNode(side_body)) {
        std::vector<observe::Standing> others;
        for (const auto& other : m.nodes)
          if (other.kind == model::NodeKind::kObject && other.id != side_body)
            others.push_back({other.footprint, other.bbox_min.z(), other.top_height});
        side_view = observe::SideViewOf({n->footprint, n->bbox_min.z(), n->top_height}, others);
      }
      if (side_view && d.manipulator.MoveSensorTo(*side_view).ok()) {
        if (auto img = d.range_sensor.Capture(*side_view); img.ok()) {
          side_before = *img.value;
          range_images.push_back("side before");
        }
      }
      if (!d.manipulator.MoveSensorTo(top_view).ok()) side_before.reset();
    }
    if (target_unmarked && !top_before) {
      st.given_up = true;
      st.failure = "saw " + std::to_string(target_node->markers.size()) +
                   " marks on its top (needs 2) and no top range image (" + top_error +
                   "): a push on it could not be observed";
      return;
    }

    // Push while the camera films.
    const auto bodies = bodies_of();
    std::vector<CameraFrame> frames;
    std::string camera_error;
    auto grab = [&](double t) {
      Stopwatch w(&timing.camera_s);
      auto f = d.camera.Capture(t);
      if (f.ok()) {
        frames.push_back(std::move(*f.value));
      } else if (camera_error.empty()) {
        camera_error = f.error;
      }
    };
    grab(0.0);
    if (!camera_error.empty()) {
      st.failure = "camera: " + camera_error;
      return;
    }
    if (!still) grab(0.0);  // a second still frame measures the mark noise before the first push
    const CameraFrame& first_still = still ? *still : frames.front();
    if (auto s = track::MarkNoiseFromStillFrames(first_still, frames.back(), bodies, o.track))
      noise.push_back(*s);
    if (frames.size() > 1) frames.erase(frames.begin());
    devices::PushRequest req;
    req.start = plan.value->start;
    req.direction = plan.value->direction;
    req.travel_after_contact_m = plan.value->travel_m;
    req.speed_m_s = o.push_speed_m_s;
    req.max_force_n = o.max_force_n;
    const double camera_before = timing.camera_s;
    std::optional<Stopwatch> push_watch(std::in_place, &timing.push_s);
    auto pushed = d.manipulator.Push(req, o.frame_interval_s, grab);
    push_watch.reset();
    timing.push_s -=
        timing.camera_s - camera_before;  // frames taken during the push are the camera's
    if (!pushed.ok()) {
      st.failure = "push failed: " + pushed.error;
      st.retry_through_centroid = plan.value->direction;
      ++out.failed_pushes;
      // Tried again once (a fault may pass); a second failure is not
      // repeated to the budget's end (random-26 at 3x: five misses of a
      // finger that touched nothing where the model had the object).
      if (++st.failed_pushes >= 2) {
        st.given_up = true;
        st.failure += "; it failed twice, so it is not pushed again";
      }
      still.reset();
      return;
    }
    grab(pushed.value->duration_s);
    st.retry_through_centroid.reset();
    if (!camera_error.empty()) {
      st.failure = "camera: " + camera_error;
      still.reset();
      return;
    }
    still = frames.back();
    // Progress within the push too: a client waits as long as progress comes.
    report(reported, "push " + std::to_string(total_pushes) + " on " + target +
                         " made; tracking its marks in " + std::to_string(frames.size()) +
                         " frames");

    // Track, fit each body's world motion, split what moved as two.
    PushLog log;
    log.object = target;
    log.plan = *plan.value;
    log.record = *pushed.value;
    log.bodies = bodies;
    {
      Stopwatch w(&timing.track_s);
      log.tracks = track::TrackMarks(frames, bodies, o.track);
    }
    Stopwatch learn_watch(&timing.learn_s);
    for (const auto& b : bodies) {
      const model::Node* n = m.FindNode(b.id);
      log.centroids.push_back(n ? n->centroid.head<2>().eval() : Eigen::Vector2d::Zero());
    }
    const double sigma_res =
        std::sqrt(2 * sigma_mark() * sigma_mark() + o.min_sigma_m * o.min_sigma_m);
    struct Seen {
      motion::Points2 before, after;
      std::optional<Motion2> motion;
      /// Of (theta, tx, ty) from the marks' fit; zero when not known.
      Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
      std::string error;  ///< why the marks gave no motion, when they did not
      /// Why there is no motion: the fit's error, or too few marks seen.
      std::string why_no_motion() const {
        return !error.empty()
                   ? error
                   : Fmt("saw %zu of its marks before and after the push (needs 2)", before.size());
      }
    };
    std::map<std::string, Seen> seen;
    std::vector<std::string> split_pieces;
    std::vector<std::string> mark_notes;  // marks given back to the body they are on
    if (!check_note.empty()) mark_notes.push_back(check_note);
    learn::SecondMotionOptions second;
    second.sigma_m = sigma_res;
    second.relative_error = o.classify.scale_error;  // the error the classifier allows for too
    // Each body's motion by its marks, and its top, to tell whose marks a
    // second group of marks on another body are.
    std::map<std::string, Motion2> own_motion;
    std::map<std::string, double> top_of;
    for (const auto& b : bodies) top_of[b.id] = b.top_height_m;
    // Where every body's marks but `id`'s lie in the frame after the push.
    auto others_marks_px = [&](const std::string& id) {
      std::vector<Eigen::Vector2d> px;
      for (const auto& bt : log.tracks.bodies) {
        const auto top = top_of.find(bt.id);
        if (bt.id == id || top == top_of.end()) continue;
        for (const auto& p : bt.last)
          if (p) px.push_back(frames.back().Project({p->x(), p->y(), top->second}));
      }
      return px;
    };
    for (const auto& bt : log.tracks.bodies) {
      motion::Points2 b, a;
      bt.Pairs(&b, &a);
      if (b.size() < 2) continue;
      if (auto f = motion::FitClosedForm(b, a); f.ok()) own_motion[bt.id] = f.value->motion;
    }
    const Eigen::Vector3d eye = frames.front().world_T_camera.translation();
    // The body other than `id` for which `fits(node, its motion, to_top)`
    // holds, where `to_top` puts a point seen at `id`'s top on that body's top
    // along the camera's ray.
    auto owner_where = [&](const std::string& id, auto&& fits) -> std::string {
      const double below_eye = eye.z() - top_of[id];
      if (!(below_eye > 0)) return "";  // the rays do not reach a top at the camera's height
      for (const auto& [other, mo] : own_motion) {
        const model::Node* on = m.FindNode(other);
        if (other == id || !on) continue;
        const double scale = (eye.z() - top_of[other]) / below_eye;
        auto to_top = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
          return eye.head<2>() + scale * (p - eye.head<2>());
        };
        if (fits(*on, mo, to_top)) return other;
      }
      return "";
    };
    // The body other than `id` that marks seen at `id`'s top moved with: a
    // neighbour's marks that the scan gave to `id` (a lower one's seen past
    // the edge of its top, a higher one's seen over it).
    // They must lie on its top and have moved with it, within a tenth of how
    // far they went (random-82: 0.8 mm over 36 mm, the marks half hidden
    // by the edge they were seen past).
    auto owner_of = [&](const std::string& id, const Seen& g) -> std::string {
      return owner_where(id, [&](const model::Node& on, const Motion2& mo, auto&& to_top) {
        if (g.before.empty()) return false;
        for (std::size_t k = 0; k < g.before.size(); ++k) {
          const Eigen::Vector2d b = to_top(g.before[k]), a = to_top(g.after[k]);
          const double moved = (a - b).norm();
          if (DistanceToPolygon(on.footprint, b) > kMarkOnTopM || moved < second.distinct_m ||
              (motion::Apply(mo, b) - a).norm() > std::max(4 * second.sigma_m, 0.1 * moved))
            return false;
        }
        return true;
      });
    };
    // The body other than `id` on whose top a mark seen at `id`'s top lies,
    // where that body's own marks stayed put: a still neighbour's mark that
    // the scan gave to `id`.
    auto still_owner_of = [&](const std::string& id, const Eigen::Vector2d& p) -> std::string {
      return owner_where(id, [&](const model::Node& on, const Motion2& mo, auto&& to_top) {
        const Eigen::Vector2d q = to_top(p);
        return DistanceToPolygon(on.footprint, q) <= kMarkOnTopM &&
               (motion::Apply(mo, q) - q).norm() <= kStillNeighbourM;
      });
    };
    for (const auto& bt : log.tracks.bodies) {
      Seen s;
      std::vector<std::size_t> mark_of;  // the node's mark index of each pair
      for (std::size_t k = 0; k < bt.first.size() && k < bt.last.size(); ++k) {
        if (!bt.first[k] || !bt.last[k]) continue;
        s.before.push_back(*bt.first[k]);
        s.after.push_back(*bt.last[k]);
        mark_of.push_back(k);
      }
      // A still neighbour's mark that the scan gave to this body stays put
      // as the body goes (random-53: a fixed carrier's mark under a free
      // box's edge; kept, it missed the box's fit by 47 mm on its next push,
      // and the box was taken for two objects): it leaves the node.
      if (s.before.size() >= 3) {
        const auto left = LeftBehind(s.before, s.after);
        const std::string owner = left ? still_owner_of(bt.id, s.before[*left]) : "";
        model::Node* node = NodeOf(&m, bt.id);
        if (!owner.empty() && node && mark_of[*left] < node->markers.size()) {
          const std::size_t gone = mark_of[*left];
          node->markers.erase(node->markers.begin() + gone);
          mark_notes.push_back(
              "one of " + bt.id +
              Fmt("'s marks stayed within %.1f mm while the others went %.0f mm as one rigid body",
                  (s.after[*left] - s.before[*left]).norm() * 1e3,
                  MissOf(Motion2{}, s.before, s.after).moved_m * 1e3) +
              ": it lies on " + owner + "'s top, and is " + owner + "'s");
          s.before.erase(s.before.begin() + *left);
          s.after.erase(s.after.begin() + *left);
          mark_of.erase(mark_of.begin() + *left);
          for (auto& k : mark_of) k -= k > gone;  // the node's marks after it moved up one
        }
      }
      if (auto groups = learn::FindSecondMotion(s.before, s.after, second)) {
        Seen a, b;
        std::vector<std::size_t> marks_a, marks_b;
        for (std::size_t k = 0; k < s.before.size(); ++k) {
          const bool in_a = std::find(groups->begin(), groups->end(), k) != groups->end();
          (in_a ? a : b).before.push_back(s.before[k]);
          (in_a ? a : b).after.push_back(s.after[k]);
          (in_a ? marks_a : marks_b).push_back(mark_of[k]);
        }
        // A group that is another body's marks leaves this node; the rest is its own.
        model::Node* node = NodeOf(&m, bt.id);
        std::string owner = owner_of(bt.id, b);
        const bool owns_a = owner.empty() && !(owner = owner_of(bt.id, a)).empty();
        if (node && !owner.empty()) {
          std::vector<std::size_t> gone = owns_a ? marks_a : marks_b;
          std::sort(gone.rbegin(), gone.rend());
          for (std::size_t k : gone)
            if (k < node->markers.size()) node->markers.erase(node->markers.begin() + k);
          mark_notes.push_back(std::to_string(gone.size()) + " of " + bt.id +
                               "'s marks moved with " + owner + " and lie on its top: they are " +
                               owner + "'s");
          s = owns_a ? b : a;
        } else {
          auto split = learn::SplitNode(&m, bt.id, a.before, b.before);
          if (split.ok()) {
            since_scan[split.value->added] = since_scan[bt.id];
            state[split.value->kept] = ArcState{};
            state[split.value->added] = ArcState{};
            for (Seen* piece : {&a, &b}) {
              auto f = fit(piece->before, piece->after);
              if (f.ok()) piece->motion = f.value->motion;
            }
            seen[split.value->kept] = a;
            seen[split.value->added] = b;
            split_pieces = {split.value->kept, split.value->added};
            mark_notes.push_back(Fmt("%zu of ", b.before.size()) + bt.id +
                                 Fmt("'s %zu marks moved otherwise than the rest: ",
                                     a.before.size() + b.before.size()) +
                                 split.value->added + " split off it as an object of its own");
            continue;
          }
        }
      }
      if (s.before.size() >= 2) {
        auto f = fit(s.before, s.after);
        if (f.ok()) {
          s.motion = f.value->motion;
          s.covariance = f.value->covariance;
        } else {
          s.error = f.error;
        }
      }
      seen[bt.id] = s;
    }
    // Three marks or fewer that no longer keep their shape hopped onto each
    // other's places on the way (random-93 at 3x: a round box fixed on a
    // carrier that turned 78 degrees in 13 mm of the finger, 1.5 mm off its
    // fit, which said 13 degrees): their pattern is searched for afresh in the
    // frame after the push. Found nowhere, or two ways, the fit stands (one
    // mark's detection may be a millimetre off: random-50's, whose fit was
    // right).
    for (const auto& b : bodies) {
      const auto it = seen.find(b.id);
      const model::Node* n = m.FindNode(b.id);
      if (it == seen.end() || !it->second.motion || it->second.before.size() > 3 || !n) continue;
      Seen& s = it->second;
      const auto [rms, moved] = MissOf(*s.motion, s.before, s.after);
      if (rms <= std::max(kMisTrackedM, kMisTrackedShare * moved)) continue;
      const Eigen::Vector2d c = n->centroid.head<2>();
      double reach = 0;
      for (const auto& mk : b.marks) reach = std::max(reach, (mk - c).norm());
      reach += pushed.value->travel_after_contact_m + kPatternMarginM;
      const int need = std::min<int>(3, static_cast<int>(b.marks.size()));
      const auto found = track::FindPattern(frames.back(), b, c, reach, others_marks_px(b.id),
                                            kPatternTolM, need, o.track);
      auto f = found ? fit(found->before, found->after) : Result<motion::MotionFit>::Fail("");
      if (f.ok()) {
        s.before = found->before;
        s.after = found->after;
        s.motion = f.value->motion;
        s.covariance = f.value->covariance;
        mark_notes.push_back(b.id + Fmt("'s marks missed their rigid fit by %.1f mm: found again "
                                        "by %.0f of them in the frame after the push",
                                        rms * 1e3, static_cast<double>(found->marks)));
      }
    }
    // Two marks that swapped places on the way keep their shape, so the test
    // above cannot see it, and the swap fits a turn of about the same size
    // the other way about another point. A body the model has on an axis in
    // the floor turns about its pin: of the two pairings, the one that keeps
    // the pin where it is stands (random-117 at 3x noise: a pinned box under
    // a wide cylinder, turned 93 degrees by its child's push, was fitted
    // turning 87 degrees the other way, its pin 70 mm off; the child was then
    // taken to have left it).
    for (auto& [id, s] : seen) {
      const model::Arc* a = SupportArc(&m, id);
      if (!s.motion || s.before.size() != 2 || !a || a->parent != model::kFloorId ||
          a->constraint.type != ConstraintType::kAxis)
        continue;
      const Eigen::Vector2d pin = a->constraint.center;
      const motion::Points2 swapped{s.after[1], s.after[0]};
      auto f = fit(s.before, swapped);
      if (!f.ok()) continue;
      const double slip = (motion::Apply(*s.motion, pin) - pin).norm();
      const double slip_swapped = (motion::Apply(f.value->motion, pin) - pin).norm();
      if (slip <= kPinSlipM || slip_swapped > kPinSlipM) continue;
      mark_notes.push_back(id + Fmt("'s two marks swapped places: as tracked, its pin would have "
                                    "gone %.0f mm, swapped %.1f mm",
                                    slip * 1e3, slip_swapped * 1e3));
      s.after = swapped;
      s.motion = f.value->motion;
      s.covariance = f.value->covariance;
    }
    // Bodies without marks, by their outlines in the top range images.
    std::map<std::string, double> outline_sigma;
    std::map<std::string, std::string> outline_error;
    std::set<std::string> outline_turn_unknown;
    // A body's one mark, where no fit of its outline put it where it was seen.
    std::map<std::string, std::pair<Eigen::Vector2d, Eigen::Vector2d>> lone_mark_missed;
    // The top range image after the push (also for a look under what moved,
    // below), taken once where it is needed.
    std::optional<RangeImage> top_after_image;
    std::string top_after_error;
    bool top_after_tried = false;
    auto take_top_after = [&]() -> const RangeImage* {
      if (!top_after_tried) {
        top_after_tried = true;
        // (The sensor is at the top view already where an image was taken before.)
        auto top_after =
            top_before || d.manipulator.MoveSensorTo(top_view).ok()
                ? d.range_sensor.Capture(top_view)
                : Result<RangeImage>::Fail("the range sensor could not be moved to the top view");
        if (top_after.ok()) {
          top_after_image = *top_after.value;
          range_images.push_back("top after");
        } else {
          top_after_error = top_after.error;
        }
      }
      return top_after_image ? &*top_after_image : nullptr;
    };
    // From the side again only for a fit that uses it: where the camera
    // followed the marks after all, no outline is fitted, and the move and
    // the image are saved.
    std::optional<RangeImage> side_after;
    bool side_after_tried = false;
    auto side_after_image = [&]() -> const RangeImage* {
      if (!side_after_tried && side_before) {
        side_after_tried = true;
        if (d.manipulator.MoveSensorTo(*side_view).ok())
          if (auto img = d.range_sensor.Capture(*side_view); img.ok()) {
            side_after = *img.value;
            range_images.push_back("side after");
          }
      }
      return side_after ? &*side_after : nullptr;
    };
    // A body's motion by its outline: from the top images before and after
    // the push (and the side view's, for `side_body`), or, where none was
    // taken before, by its footprint in the image after.
    auto by_outline = [&](const std::string& id, const std::vector<Motion2>& starts = {}) {
      const model::Node* n = m.FindNode(id);
      const RangeImage* top_after = take_top_after();
      if (!top_after) {
        outline_error[id] = "no top range image after the push (" + top_after_error + ")";
        return;
      }
      // Its neighbours on the same base, whose sides stand in its height
      // band, where they were and, where the push moved them, where they
      // went (a view from the side sees the sides of a flush neighbour it
      // shoved along).
      std::vector<Polygon2> others;
      for (const auto& other : m.nodes) {
        if (other.kind != model::NodeKind::kObject || other.id == id ||
            std::abs(other.bbox_min.z() - n->bbox_min.z()) >= kSameBaseM)
          continue;
        others.push_back(other.footprint);
        if (const auto it = seen.find(other.id); it != seen.end() && it->second.motion)
          others.push_back(learn::MovePolygon(other.footprint, *it->second.motion));
      }
      // Its one mark, too few for a motion of its own, tells the outline's
      // fits apart (random-115: a pinned box under a tall cylinder turned
      // 88 degrees; its one mark showed it, its outline fitted 3 degrees).
      // (Two marks that gave no motion did not move as one rigid body: one
      // of them is wrong, and nothing tells which.)
      std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> marks;
      if (const auto it = seen.find(id); it != seen.end() && !it->second.motion &&
                                         it->second.before.size() == 1 && n->markers.size() == 1)
        marks.emplace_back(it->second.before[0], it->second.after[0]);
      const bool round = learn::IsRound(n->footprint);
      auto fit = [&] {
        if (!top_before)
          return track::LocateFootprint(*top_after, n->footprint, n->bbox_min.z(), n->top_height,
                                        round, kOutline, others, marks, starts);
        std::vector<track::OutlineView> views{{&*top_before, top_after}};
        if (id == side_body)
          if (const RangeImage* side = side_after_image()) views.push_back({&*side_before, side});
        return track::TrackOutline(views, n->footprint, n->bbox_min.z(), n->top_height, round,
                                   kOutline, others, marks, starts);
      };
      const auto t = fit();
      if (!t.ok()) {
        outline_error[id] = t.error;
        return;
      }
      if (t.value->side_points > 0)
        mark_notes.push_back(id + Fmt("'s outline was fitted from the top and from the side (%d "
                                      "of its %d points)",
                                      t.value->side_points, t.value->points));
      if (t.value->mark_miss_m && *t.value->mark_miss_m > kOutline.mark_agree_m)
        lone_mark_missed[id] = marks.front();
      // Four points about the centroid stand in for marks.
      Seen s;
      const Eigen::Vector2d c = n->centroid.head<2>();
      for (const Eigen::Vector2d& off : {Eigen::Vector2d(0.015, 0), Eigen::Vector2d(-0.015, 0),
                                         Eigen::Vector2d(0, 0.015), Eigen::Vector2d(0, -0.015)}) {
        s.before.push_back(c + off);
        s.after.push_back(motion::Apply(t.value->motion, c + off));
      }
      s.motion = t.value->motion;
      seen[id] = s;
      outline_sigma[id] = t.value->sigma_m;
      if (!t.value->angle_known) outline_turn_unknown.insert(id);
    };
    // A round outline shows where the centre went, not the turn: two or
    // more of its marks in the frame after the push give that, where the
    // tracker lost them on the way (random-27 at 3x: a carrier's three
    // marks, hidden under its child when the push began, all three in
    // view at its end).
    auto turn_by_marks = [&](const std::string& id) {
      const model::Node* n = m.FindNode(id);
      const auto it = seen.find(id);
      if (!n || n->markers.empty() || !outline_turn_unknown.count(id) || it == seen.end() ||
          !it->second.motion)
        return;
      const auto body = std::find_if(bodies.begin(), bodies.end(),
                                     [&](const track::Body& b) { return b.id == id; });
      if (body == bodies.end()) return;
      const CameraFrame& last = frames.back();
      const std::vector<Eigen::Vector2d> taken = others_marks_px(id);
      const Eigen::Vector2d c = n->centroid.head<2>();
      const Eigen::Vector2d c_after = motion::Apply(*it->second.motion, c);
      const double tolerance = std::max(kTurnByMarksM, 3 * outline_sigma[id]);
      const auto turn = track::TurnAboutKnownCentre(last, *body, c, c_after, taken, tolerance,
                                                    kTurnByMarksMaxRad, o.track);
      // Two marks or more: their own rigid fit, as good as tracked marks
      // (one mark's turn would carry the outline's error in its place).
      if (!turn || turn->marks < 2) return;
      auto f = motion::FitClosedForm(turn->before, turn->after);
      if (!f.ok() || (motion::Apply(f.value->motion, c) - c_after).norm() > tolerance) return;
      const Motion2 mo = f.value->motion;
      Seen& s = it->second;
      s.before = turn->before;
      s.after = turn->after;
      s.motion = mo;
      s.covariance = f.value->covariance;
      outline_turn_unknown.erase(id);
      outline_sigma.erase(id);
      mark_notes.push_back(id + Fmt(" turned %.1f degrees about its outline's centre, by %d of "
                                    "its marks",
                                    mo.theta * 180 / M_PI, turn->marks));
    };
    if (top_before) {
      take_top_after();
      if (target_unmarked) by_outline(target);
      // Its two marks gave no motion: its outline does, if it can.
      if (target_marks_spare_none && !(seen.count(target) && seen[target].motion)) {
        const std::string marks = seen[target].why_no_motion();
        by_outline(target);
        if (outline_error.count(target)) {
          seen[target].error =
              marks + "; its outline in the range images: " + outline_error[target];
          outline_error.erase(target);
        } else {
          mark_notes.push_back(marks + ": followed by its outline in the range images");
        }
      }
      // (A carrier the camera tracked with too few marks is in `seen`
      // without a motion: its outline is all there is.)
      if ((parent_unmarked || parent_marks_at_risk) &&
          !(seen.count(parent) && seen[parent].motion)) {
        if (top_after_image && StayedStill(*top_before, *top_after_image, m, parent)) {
          seen[parent].motion = Motion2{};
        } else {
          // (It may have gone with its child, as one fixed on it does: the
          // child's motion from its marks. One from the child's own outline
          // carries that fit's error, and no turn where the child is round.)
          std::vector<Motion2> starts;
          if (const auto cs = seen.find(target);
              cs != seen.end() && cs->second.motion && !outline_sigma.count(target))
            starts.push_back(*cs->second.motion);
          by_outline(parent, starts);
          turn_by_marks(parent);
          // Only its child moved it, by friction: an outline that went
          // farther (the child uncovered more of it, and the fit slid with
          // what came into view) is not the carrier's motion. As far as the
          // child's motion takes the carrier's centre is not farther (random-88
          // at 3x: a disc under a box fixed on it, turned with it, went
          // 17 mm, the box's centroid 13 mm).
          const Seen& ps = seen[parent];
          const Seen& cs = seen[target];
          const model::Node* pn = m.FindNode(parent);
          if (ps.motion && cs.motion && pn && target_node) {
            const Eigen::Vector2d pc = pn->centroid.head<2>();
            const Eigen::Vector2d cc = target_node->centroid.head<2>();
            const double carrier_went = (motion::Apply(*ps.motion, pc) - pc).norm();
            const double child_went = std::max((motion::Apply(*cs.motion, cc) - cc).norm(),
                                               (motion::Apply(*cs.motion, pc) - pc).norm());
            if (carrier_went > child_went + kCarrierOutrunsChildM) {
              seen.erase(parent);
              outline_sigma.erase(parent);
              outline_turn_unknown.erase(parent);
              outline_error[parent] =
                  Fmt("its outline moved %.1f mm, farther than the child on it (%.1f mm)",
                      carrier_went * 1e3, child_went * 1e3);
            }
          }
        }
      }
    }
    // Marks lost on the way where no image was taken before the push (none
    // seemed needed): without a motion, the node of the pushed body, or of
    // its carrier, would stay where it was, where no object is now
    // (random-703 at 3x: a bounded box lost 2 of its 3 marks under the box
    // it carries; random-396 at 3x: a rail's marks all went under its fixed
    // child). Its footprint, fitted in a top range image taken now, says
    // where it went. (A carrier settled as fixed did not move.)
    if (!top_before && split_pieces.empty()) {
      for (const std::string& id : {target, parent}) {
        const auto it = seen.find(id);
        if (id == model::kFloorId || !m.FindNode(id) || (it != seen.end() && it->second.motion))
          continue;
        if (const auto st_it = state.find(id);
            id == parent && st_it != state.end() && st_it->second.verdict.settled &&
            st_it->second.verdict.constraint.type == ConstraintType::kFixed)
          continue;
        const std::string marks = it != seen.end() ? it->second.why_no_motion()
                                  : id == parent   ? "no marks on " + id
                                                   : Seen{}.why_no_motion();
        std::vector<Motion2> starts;  // a carrier may have gone with its child
        if (const auto cs = seen.find(target);
            id == parent && cs != seen.end() && cs->second.motion)
          starts.push_back(*cs->second.motion);
        by_outline(id, starts);
        if (outline_error.count(id)) {
          seen[id].error =
              marks + "; its footprint in the top range image after the push: " + outline_error[id];
          outline_error.erase(id);
        } else {
          mark_notes.push_back(id + ": " + marks +
                               ": found by its footprint in the top range image after the push");
        }
      }
    }
    // A pushed body with no marks whose turn its outline cannot show (round,
    // or no outline at all) turns what rides on it: the marks of a child that
    // moved with it are its own motion (random-80: a covered cylinder on its
    // axis turned 1.4 degrees before the force limit, and the box fixed on it
    // with it; the cylinder's round outline showed nothing). Only where the
    // outline shows no slide: one that slid keeps its outline, since a round
    // body slid by a finger with no grip does not turn, as a rail does not
    // (under that fault, 6 free bodies at 3x became rails). The child must
    // agree with the outline's translation, where there is one.
    std::string rider;  // the child whose marks stand for the target's
    const model::Node* pushed_node = target_unmarked ? m.FindNode(target) : nullptr;
    if (pushed_node) {
      const auto own = seen.find(target);
      const Motion2* outline_motion =
          own != seen.end() && own->second.motion ? &*own->second.motion : nullptr;
      const Eigen::Vector2d c = pushed_node->centroid.head<2>();
      // No outline motion, or a round outline that did not slide.
      const bool take_rider = !outline_motion || (outline_turn_unknown.count(target) &&
                                                  (motion::Apply(*outline_motion, c) - c).norm() <=
                                                      kRiderOutlineStillM);
      const auto sg = outline_sigma.find(target);
      const double allowed =
          std::max(kRiderAgreesM, 3 * (sg == outline_sigma.end() ? 0.0 : sg->second));
      // Nor where the outline's fit missed the body's one mark, and a child's
      // marks put it where it was seen (random-115: a pinned box under a tall
      // cylinder turned 88 degrees; its outline, half hidden, fitted 3, 41 mm
      // off its mark, and the box was bounded at 0.75). A lone mark may be
      // taken for another of its body's, unseen at the scan (under occluded
      // marks, 4 to 20 mm off): only a child that agrees with it overrules.
      const auto lone = lone_mark_missed.find(target);
      const bool by_lone_mark_possible = lone != lone_mark_missed.end();
      // A child is looked for only where one of the two rules can apply.
      if (take_rider || by_lone_mark_possible) {
        for (const auto& child : m.nodes) {
          const model::Arc* ca = m.SupportOf(child.id);
          const auto cs = seen.find(child.id);
          if (!ca || ca->parent != target || cs == seen.end() || !cs->second.motion ||
              cs->second.before.size() < 2)
            continue;
          const bool by_lone_mark =
              by_lone_mark_possible &&
              (motion::Apply(*cs->second.motion, lone->second.first) - lone->second.second)
                      .norm() <= kOutline.mark_agree_m;
          if (!take_rider && !by_lone_mark) continue;
          if (!by_lone_mark && outline_motion &&
              (motion::Apply(*cs->second.motion, c) - motion::Apply(*outline_motion, c)).norm() >
                  allowed)
            continue;
          seen[target] = cs->second;  // (outline_motion is not used after this)
          outline_sigma.erase(target);
          outline_turn_unknown.erase(target);
          outline_error.erase(target);
          mark_notes.push_back("its motion is that of " + child.id + "'s marks, which rode on it");
          rider = child.id;
          break;
        }
      }
    }

    // Which part the finger pushed (after a split, the one nearest the contact).
    std::vector<std::string> evidence_for = {target};
    if (!split_pieces.empty() &&
        std::find(split_pieces.begin(), split_pieces.end(), target) != split_pieces.end())
      evidence_for = split_pieces;

    // Evidence and classification for the pushed arc(s), before the geometry moves.
    std::ostringstream outcome;
    std::optional<double> friction_from_work;  // of the pushed body (not after a split)
    for (const auto& id : evidence_for) {
      ArcState& as = state[id];
      model::Arc* a = SupportArc(&m, id);
      const Seen& cs = seen[id];
      const std::string par = a->parent;
      const Motion2 par_since = since_scan[par];
      const auto par_it = seen.find(par);
      const Seen* ps = par_it == seen.end() ? nullptr : &par_it->second;
      std::optional<Motion2> par_motion;
      std::optional<double> carrier_rail_sigma;  // a rail carrier's marks about its slide
      bool carrier_turn_assumed = false;
      if (par == model::kFloorId) {
        par_motion = Motion2{};
      } else if (ps && ps->motion) {
        par_motion = ps->motion;
        // A round outline does not show its turn: of a carrier that moved,
        // the child's motion relative to it is taken as if it had not turned,
        // and the classifier neither trusts the child's relative turn nor
        // gives the verdict more than a guess's confidence.
        // So is one that stayed in place but is known to turn there: an axis
        // (the cylinder of random-7, covered by the box on it and seen from
        // the side: the box was free at 0.75 on a carrier taken as not turned).
        const auto carrier = state.find(par);
        const bool turns_in_place =
            carrier != state.end() && carrier->second.verdict.settled &&
            carrier->second.verdict.constraint.type == ConstraintType::kAxis;
        carrier_turn_assumed =
            outline_turn_unknown.count(par) && (par_motion->t.norm() > 0.001 || turns_in_place);
        // A carrier settled as a rail on the floor does not turn, and slides
        // only along its rail: its marks' (or round outline's) mean slide
        // along the rail is its motion (random-95 at 3x: an axis on a rail,
        // whose centre the outline's error across the rail put 2.4 mm off).
        // Marks' spread about that slide is what their fit missed by, and goes
        // to the child's noise: two marks fit any motion exactly, a wrong turn
        // too (random-76 at 3x: one seen past a taller child's edge turned the
        // rail by 5 mrad, 0.2 mm off at that mark; a pinned child was bounded).
        // Marks that strayed farther from a rail's slide show a carrier that
        // did not move as a rail: their fit stands (random-111 under the
        // slipping finger: a bounded carrier called a rail, 7 mm off).
        if (const auto rail = RailOnTheFloor(par); rail && !ps->before.empty()) {
          double slid = 0;
          for (std::size_t k = 0; k < ps->before.size(); ++k)
            slid += rail->dot(ps->after[k] - ps->before[k]) / ps->before.size();
          const Eigen::Vector2d along = *rail * slid;
          double sq = 0;
          for (std::size_t k = 0; k < ps->before.size(); ++k)
            sq += (ps->after[k] - ps->before[k] - along).squaredNorm();
          const double spread = std::sqrt(sq / ps->before.size());
          const bool outline_only = outline_turn_unknown.count(par) > 0;
          if (outline_only || spread <= kRailCarrierSpreadM) {
            par_motion->theta = 0;
            par_motion->t = along;
            carrier_turn_assumed = false;
            if (!outline_only) carrier_rail_sigma = spread;
          }
        }
      }
      // A round carrier whose outline's centre went where the child's motion
      // takes it, some way off, turned with the child: they moved as one
      // (random-88: a box fixed on a free disc it covers, pushed with a
      // moment, turned both 40 degrees; taken as the disc not turning, the
      // box slid 4 mm on it and was bounded). Only where the other reading,
      // the child turning on a pin at its own centre while the carrier slid
      // without turning, puts the carrier's centre elsewhere: the two differ
      // by 2 d sin(turn / 2), d the child's centroid's distance from the
      // carrier's centre (the desk's cup, pinned at its saucer's centre,
      // turned and the saucer's outline followed either way: it was fixed at
      // 0.50 under occluded marks).
      if (carrier_turn_assumed && cs.motion && std::abs(cs.motion->theta) >= kRiderMinTurnRad) {
        const model::Node* pn = m.FindNode(par);
        const model::Node* cn = m.FindNode(id);
        const auto sg = outline_sigma.find(par);
        if (pn && cn && sg != outline_sigma.end()) {
          const Eigen::Vector2d pc = pn->centroid.head<2>(), cc = cn->centroid.head<2>();
          const Eigen::Vector2d went = motion::Apply(*par_motion, pc);
          const Eigen::Vector2d as_one = motion::Apply(*cs.motion, pc);
          const Eigen::Vector2d pinned = pc + (motion::Apply(*cs.motion, cc) - cc);
          const double tolerance = std::max(kMovedAsOneM, 3 * sg->second);
          if ((went - pc).norm() >= kMovedAsOneFarM && (as_one - went).norm() <= tolerance &&
              (pinned - went).norm() > 2 * tolerance) {
            par_motion = *cs.motion;
            carrier_turn_assumed = false;
            mark_notes.push_back(par + "'s round outline went where " + id +
                                 "'s motion takes it: taken as turned with it");
          }
        }
      }
      // A carrier known to turn on its axis, whose turn no one saw (a round
      // outline, or none): a child that turned about that axis turned with
      // it (random-80: a box fixed on a covered cylinder on its axis, pushed,
      // turned both; taken as the carrier still, the box had moved on it).
      if (par != model::kFloorId && cs.motion &&
          (!ps || !ps->motion || outline_turn_unknown.count(par))) {
        const auto carrier = state.find(par);
        const auto pivot = motion::FixedPoint(*cs.motion);
        if (carrier != state.end() && carrier->second.verdict.settled &&
            carrier->second.verdict.constraint.type == ConstraintType::kAxis && pivot &&
            std::abs(cs.motion->theta) >= kRiderMinTurnRad &&
            (*pivot - carrier->second.verdict.constraint.center).norm() <= kRiderPivotM) {
          par_motion = *cs.motion;
          carrier_turn_assumed = false;
          mark_notes.push_back(id + " turned about " + par +
                               "'s axis: taken as its carrier's turn");
        }
      }
      // Neither marks nor outline followed the carrier (hidden under a wider
      // child: random-7). If the finger itself never moved it, the child's
      // friction did not either, as far as the model can tell.
      std::optional<double> carrier_still_confidence;
      if (!par_motion) {
        const auto carrier = state.find(par);
        if (carrier != state.end() && carrier->second.verdict.settled &&
            carrier->second.verdict.constraint.type == ConstraintType::kFixed) {
          par_motion = Motion2{};
          carrier_still_confidence = carrier->second.verdict.constraint.confidence;
        } else if (carrier != state.end() && carrier->second.verdict.settled &&
                   carrier->second.verdict.constraint.type == ConstraintType::kAxis) {
          // On its axis it cannot have gone anywhere; how far it turned no one
          // saw: taken as not at all, and the verdict is a guess.
          par_motion = Motion2{};
          carrier_turn_assumed = true;
        }
      }
      model::PushEvidence ev;
      ev.direction = plan.value->direction;
      ev.distance = pushed.value->travel_after_contact_m;
      ev.peak_force_n = pushed.value->peak_force_n;
      ev.point = plan.value->start;
      for (const auto& sm : pushed.value->path) {
        if (sm.force_n > 0) {
          ev.point = sm.finger - o.planner.finger_radius_m *
                                     Eigen::Vector3d(ev.direction.x(), ev.direction.y(), 0);
          break;
        }
      }
      if (cs.motion) ev.motion = *cs.motion;
      learn::PushObservation obs;
      obs.blocked = pushed.value->blocked;
      {
        std::vector<double> contact = ContactForces(*pushed.value);
        if (!contact.empty()) {
          std::nth_element(contact.begin(), contact.begin() + contact.size() / 2, contact.end());
          obs.median_force_n = contact[contact.size() / 2];
          obs.peak_force_n = pushed.value->peak_force_n;
        }
      }
      obs.through_centroid = intent.kind == learn::PushIntent::Kind::kThroughCentroid;
      obs.moment_arm_m = plan.value->moment_arm_m;
      obs.finger_travel_m = pushed.value->travel_after_contact_m;
      // (Followed by the marks of what rode on it: by that body's path.)
      const std::string& tracked_as = id == target && !rider.empty() ? rider : id;
      for (const auto& bt : log.tracks.bodies) {
        const model::Node* n = m.FindNode(id);
        // (A body that split has no one path to judge by.)
        if (bt.id == tracked_as && n && !bt.path.empty() && split_pieces.empty()) {
          const track::BodyTrack* carrier = nullptr;
          for (const auto& pt : log.tracks.bodies)
            if (pt.id == par && !pt.path.empty() && pt.frames_coasted == 0) carrier = &pt;
          if (auto end = MeasureEndOfContact(*pushed.value, frames, bt, carrier,
                                             n->centroid.head<2>(), o.push_speed_m_s)) {
            obs.end_speed_ratio = end->speed_ratio;
            obs.end_turn_per_m = end->turn_per_m;
            obs.end_contact_cos = end->contact_cos;
            obs.end_heading_rad = end->heading_rad;
            obs.end_arm_m = end->arm_m;
          }
          friction_from_work = FrictionFromWork(*pushed.value, bt, n->footprint);
          // On the floor only: relative to a carrier whose per-frame turn
          // comes from a few marks, a true axis's centre seemed to wander by
          // 5.7 mm (random-16 at 3x).
          if (par == model::kFloorId) obs.pivot_drift_m = PivotDrift(bt);
        }
      }
      // Followed by its outline: how far the contact point went along the
      // push, over the finger's travel, stands in for the end speed.
      if (outline_sigma.count(id) && cs.motion && pushed.value->travel_after_contact_m > 0) {
        const Eigen::Vector2d c = ev.point.head<2>();
        obs.end_speed_ratio = std::clamp((motion::Apply(*cs.motion, c) - c).dot(ev.direction) /
                                             pushed.value->travel_after_contact_m,
                                         0.0, 1.0);
      }
      // Stopped against a neighbour, not by a bound of its own: no evidence of
      // bounds. Unless a bound already stopped it the other way: then this
      // side's limit is the neighbour, as far as the model can tell.
      const bool other_side = as.verdict.constraint.type == ConstraintType::kBounded &&
                              as.verdict.next == learn::NextPush::kBoundedSide;
      const bool went_aside =
          obs.end_heading_rad && *obs.end_heading_rad > o.classify.free_heading_max_rad;
      // (A force that rose short of the force limit may be a neighbour's too.)
      const bool blocked_as_seen = obs.blocked;
      const double end_speed_as_seen = obs.end_speed_ratio;
      const std::optional<double> end_heading_as_seen = obs.end_heading_rad;
      if ((obs.end_speed_ratio < o.classify.doubtful_ratio || obs.blocked || went_aside ||
           learn::PressedAgainstABound(obs, o.classify)) &&
          cs.motion) {
        const model::Node* n = m.FindNode(id);
        const Polygon2 moved = learn::MovePolygon(n->footprint, *cs.motion);
        const double base = a->contact_height.value_or(0.0);
        for (const auto& other : m.nodes) {
          if (other.kind != model::NodeKind::kObject || other.id == id || other.id == par ||
              other.footprint.size() < 3)
            continue;
          const model::Arc* oa = m.SupportOf(other.id);
          if (!oa || oa->parent == id) continue;
          // One wholly below or above it cannot hold it back (random-117 at
          // 3x: a low part beside the carrier, under a child pushed over it).
          if (other.top_height < base + kHeightOverlapM ||
              oa->contact_height.value_or(0.0) > n->top_height - kHeightOverlapM)
            continue;
          auto it = seen.find(other.id);
          // A neighbour already known to slide freely that its marks saw
          // stay put was not pushed, so it held nothing back (random-54: a
          // bounded box at its stop beside a free one it stood flush with).
          const bool seen_still = it != seen.end() && it->second.motion &&
                                  it->second.motion->t.norm() < kStillNeighbourM &&
                                  std::abs(it->second.motion->theta) < kStillNeighbourRad;
          const auto known = state.find(other.id);
          const bool known_free = known != state.end() && known->second.verdict.settled &&
                                  known->second.verdict.constraint.type == ConstraintType::kFree;
          if (seen_still && known_free) continue;
          const Polygon2 there = it != seen.end() && it->second.motion
                                     ? learn::MovePolygon(other.footprint, *it->second.motion)
                                     : other.footprint;
          // The force limit stops it only against a neighbour ahead: one it
          // stood flush against and was pushed away from is still as near.
          // A slowdown may be a turn into a neighbour beside it, but a push
          // through the centroid does not turn it: only one ahead, within
          // 60 degrees of the push, stops that (random-109: a bounded box
          // pressed at 15 N against its bound, a free box flush beside it).
          const Eigen::Vector2d ahead = PolygonCentroid(there) - PolygonCentroid(moved);
          const bool in_the_way =
              obs.through_centroid
                  ? ahead.norm() > 0 && ahead.normalized().dot(ev.direction) > kNeighbourAheadCos
                  : !obs.blocked || ahead.dot(ev.direction) > 0;
          const bool touching = decompose::ConvexDistance(moved, there) < o.neighbour_contact_m;
          if (touching) obs.stopped_touching_neighbour = true;
          // How far it went: pushed ahead to the force limit, one known free
          // did not stop it (random-509, 538: free boxes pushed 9 and 21 mm).
          const double went = (PolygonCentroid(there) - PolygonCentroid(other.footprint)).norm();
          const bool pushed_ahead = blocked_as_seen && went >= kPushedAheadM;
          if (in_the_way && touching && pushed_ahead && known_free) {
            mark_notes.push_back(other.id + Fmt(", free, went %.1f mm ahead of ", went * 1e3) + id +
                                 ": the force limit stopped " + id + ", not " + other.id);
            continue;
          }
          if (in_the_way && touching) {
            if (other_side) {
              as.bounded_by = other.id;
            } else {
              if (pushed_ahead)
                as.pushed_ahead.push_back({as.observations.size(), other.id, went,
                                           end_speed_as_seen, end_heading_as_seen});
              obs.end_speed_ratio = 1.0;
              obs.end_heading_rad.reset();
              obs.blocked = false;
              obs.stopped_by_neighbour = true;
              as.failure = "stopped against " + other.id;
            }
          }
        }
      }
      obs.touched = pushed.value->touched;
      obs.direction = Rotate(-par_since.theta, ev.direction);
      obs.own_turn_seen = !outline_turn_unknown.count(id);
      obs.turn_seen = obs.own_turn_seen && !carrier_turn_assumed;
      obs.carrier_turn_assumed = carrier_turn_assumed;
      obs.carrier_still_confidence = carrier_still_confidence;
      if (par != model::kFloorId && par_motion) {
        const model::Node* n = m.FindNode(id);
        if (n) {
          const Eigen::Vector2d c = n->centroid.head<2>();
          obs.carrier_moved_m = (motion::Apply(*par_motion, c) - c).norm();
          obs.carrier_along_m = (motion::Apply(*par_motion, c) - c).dot(ev.direction);
          if (cs.motion)
            obs.slid_on_carrier_m =
                (motion::Apply(*cs.motion, c) - c).dot(ev.direction) - obs.carrier_along_m;
        }
      }
      obs.extra_sigma_m = std::hypot(outline_sigma.count(id) ? outline_sigma[id] : 0.0,
                                     outline_sigma.count(par) ? outline_sigma[par] : 0.0);
      obs.outline_tracked = outline_sigma.count(id) || outline_sigma.count(par);
      // The carrier's own fit errs too, and its turn's error grows with the
      // distance to the child's marks (two marks 14 mm apart on a covered
      // carrier turn it by about 3 mrad of noise at 3x noise: 0.1 mm at the
      // child's marks).
      if (ps)
        obs.extra_sigma_m = std::hypot(
            obs.extra_sigma_m,
            carrier_rail_sigma ? *carrier_rail_sigma : CarriedSigma(ps->covariance, cs.after));
      if (!cs.motion) {
        as.failure = outline_error.count(id)
                         ? "its outline in the range images: " + outline_error[id]
                         : cs.why_no_motion();
        // Where it went is not known now: pushing again would be blind.
        as.given_up = true;
      } else if (!par_motion) {
        as.carrier_marks_lost = true;
        const std::string marks = ps && !ps->error.empty() ? ps->error : "no marks on " + par;
        as.failure = "its parent's motion was not seen (" + marks +
                     (outline_error.count(par) ? "; its outline: " + outline_error[par] : "") + ")";
        // Neither marks nor outline follow the carrier, and the next push on
        // this child would move it again: that would be as blind.
        if (outline_error.count(par)) as.given_up = true;
      } else {
        as.carrier_marks_lost = false;
        ev.relative_motion = motion::Compose(motion::Inverse(*par_motion), *cs.motion);
        for (std::size_t k = 0; k < cs.before.size(); ++k)
          obs.world_motion_m = std::max(obs.world_motion_m, (cs.after[k] - cs.before[k]).norm());
        const Motion2 to_ref = motion::Inverse(par_since);
        for (std::size_t k = 0; k < cs.before.size(); ++k) {
          obs.before.push_back(motion::Apply(to_ref, cs.before[k]));
          obs.after.push_back(
              motion::Apply(to_ref, motion::Apply(motion::Inverse(*par_motion), cs.after[k])));
        }
        as.failure.clear();
      }
      // A graze tells nothing of how the body is held; taken as a hold, it
      // was "fixed, or a rail across that push" (random-26 under the
      // slipping finger: 0.02 N over 10 mm of finger on a free box, then a
      // rail at 0.91). It is pushed again through its centroid, as a push
      // that failed is.
      if (id == target && cs.motion && par_motion && !obs.blocked &&
          obs.world_motion_m < kGrazeMoveM && obs.peak_force_n < kGrazeForceN) {
        obs.touched = false;
        as.failure = Fmt("the finger only grazed it (%.2f N at most; it moved %.2f mm)",
                         obs.peak_force_n, obs.world_motion_m * 1e3);
        as.retry_through_centroid = plan.value->direction;
        if (++as.failed_pushes >= 2) {
          as.given_up = true;
          as.failure += "; twice, so it is not pushed again";
        }
      }
      as.observations.push_back(obs);
      a->pushes.push_back(ev);
      if (id != target) ++as.pushes;
    }

    // A body the scan stood on the floor that went with the pushed one as one
    // rigid body, to within the marks' noise, and rises above its top while
    // touching it, stands on it (random-65: a box on a free box that it
    // overhangs, carved down to the floor under the overhang; a neighbour
    // pushed ahead slips or turns against the pusher instead). Its pushes so
    // far were relative to the floor: its arc starts afresh on the new carrier.
    const auto target_seen = seen.find(target);
    if (split_pieces.empty() && target_seen != seen.end() && target_seen->second.motion &&
        !outline_sigma.count(target)) {
      const Motion2 with = *target_seen->second.motion;
      const model::Node* carrier = m.FindNode(target);
      for (const auto& [id, s] : seen) {
        const model::Node* n = m.FindNode(id);
        const model::Arc* a = m.SupportOf(id);
        if (!carrier || id == target || !s.motion || outline_sigma.count(id) ||
            s.before.size() < 2 || !n || !a || a->parent != model::kFloorId ||
            n->top_height < carrier->top_height + kHeightOverlapM ||
            decompose::ConvexDistance(n->footprint, carrier->footprint) > o.neighbour_contact_m)
          continue;
        const auto [rms, moved] = MissOf(with, s.before, s.after);
        if (moved < kRideMinMoveM || rms > std::max(4 * sigma_res, kRideShare * moved)) continue;
        if (learn::StandOn(&m, id, target).ok()) {
          state[id] = ArcState{};
          mark_notes.push_back(id +
                               Fmt(" went %.0f mm with it as one rigid body (%.2f mm off) "
                                   "and rises above it: ",
                                   moved * 1e3, rms * 1e3) +
                               id + " stands on " + target + ", not on the floor");
        }
      }
    }
    const Motion2 target_since_before = since_scan[target];
    // Move the graph's geometry by what each body did.
    for (auto& [id, s] : seen) {
      if (!s.motion) continue;
      model::Node* n = NodeOf(&m, id);
      if (!n) continue;
      learn::MoveNode(n, *s.motion);
      since_scan[id] = motion::Compose(*s.motion, since_scan[id]);
      for (auto& mk : n->markers) {  // snap to where the marks were seen
        double best = 0.002;
        for (const auto& p : s.after) {
          if ((p - mk.head<2>()).norm() < best) {
            best = (p - mk.head<2>()).norm();
            mk.head<2>() = p;
          }
        }
      }
      model::Arc* a = SupportArc(&m, id);
      if (a) {
        a->contact_polygon = learn::MovePolygon(a->contact_polygon, *s.motion);
        // The free space stays where the carrier is, so it is not moved.
      }
    }
    // What nobody saw (no marks, no outline: every mark hidden, say) rode
    // along on its carrier, as far as anyone can tell: without this its node
    // stays where the carrier left it, and its next push is planned there.
    std::map<std::string, Motion2> moved;
    for (const auto& [id, s] : seen)
      if (s.motion) moved[id] = *s.motion;
    for (bool more = true; more;) {
      more = false;
      for (const auto& a : m.arcs) {
        if (a.kind != model::ArcKind::kSupport || seen.count(a.child) || moved.count(a.child) ||
            !moved.count(a.parent))
          continue;
        model::Node* n = NodeOf(&m, a.child);
        if (!n) continue;
        const Motion2 carried = moved[a.parent];
        learn::MoveNode(n, carried);
        since_scan[a.child] = motion::Compose(carried, since_scan[a.child]);
        moved[a.child] = carried;
        more = true;
      }
    }
    for (auto& a : m.arcs)
      if (a.kind == model::ArcKind::kSupport && !seen.count(a.child) && moved.count(a.child))
        a.contact_polygon = learn::MovePolygon(a.contact_polygon, moved[a.child]);

    // A stack the scan saw as one object (a top as wide as what it stands
    // on: random-49, two discs of one radius): the marks are the top
    // layer's, and a push on it may move only that layer. Where the object
    // was and no longer is, a top range image then shows the lower layer's
    // top instead of the floor. The lower layer is taken to stand where the
    // scan saw the object (had the two moved together, the floor would show
    // there, and nothing is split).
    std::string left_behind_note;
    // Where the scan saw the pushed body, when its marks took it far enough
    // from there, and this push far enough, to look under it.
    auto look_under_where = [&]() -> std::optional<Polygon2> {
      if (!(o.look_under_after_m > 0) || !split_pieces.empty() || target_seen == seen.end() ||
          !target_seen->second.motion || outline_sigma.count(target))
        return std::nullopt;
      const model::Node* n = m.FindNode(target);
      const Polygon2 scanned =
          learn::MovePolygon(n->footprint, motion::Inverse(since_scan[target]));
      const Polygon2 before = learn::MovePolygon(scanned, target_since_before);
      double from_scan = 0, this_push = 0;
      for (std::size_t k = 0; k < scanned.size(); ++k) {
        from_scan = std::max(from_scan, (n->footprint[k] - scanned[k]).norm());
        this_push = std::max(this_push, (n->footprint[k] - before[k]).norm());
      }
      if (from_scan < o.look_under_after_m || this_push < kLookUnderPushM) return std::nullopt;
      return scanned;
    };
    // Every object but `a` and `b`, as it stands.
    auto others_than = [&](const std::string& a, const std::string& b) {
      std::vector<learn::Neighbour> others;
      for (const auto& other : m.nodes)
        if (other.kind == model::NodeKind::kObject && other.id != a && other.id != b)
          others.push_back({other.footprint, other.top_height});
      return others;
    };
    // The top range image after the push, taken once.
    auto top_after = [&]() {
      if (!top_after_image) {
        auto moved_to = d.manipulator.MoveSensorTo(top_view);
        auto img = moved_to.ok() ? d.range_sensor.Capture(top_view)
                                 : Result<RangeImage>::Fail(moved_to.error);
        if (img.ok()) {
          top_after_image = *img.value;
          range_images.push_back("top after");
        } else {
          left_behind_note = "no top range image to look under it (" + img.error + ")";
        }
      }
    };
    if (const auto scanned_at = parent == model::kFloorId ? look_under_where() : std::nullopt) {
      Stopwatch look_watch(&timing.look_under_s);
      ++out.looks_under;
      top_after();
      const model::Node* n = m.FindNode(target);
      const auto left =
          top_after_image
              ? learn::FindLeftBehind(*top_after_image, *scanned_at, n->footprint, n->bbox_min.z(),
                                      n->top_height, others_than(target, ""), o.left_behind)
              : std::nullopt;
      if (left) {
        auto split = learn::SplitUnder(&m, target, *scanned_at, left->top_m);
        if (split.ok()) {
          state[split.value->added] = ArcState{};
          since_scan[split.value->added] = Motion2{};
          ++out.layers_found;
          left_behind_note = "it left a layer behind where the scan saw it: " + split.value->added +
                             Fmt(", top %.0f mm (%d range returns), now under it",
                                 left->top_m * 1e3, left->returns);
        }
      }
    }
    // The other way round, a child beside the object it was flush against,
    // whose lower part the scan gave to that object and stood the child on it
    // (random-99 at 1x: a free box beside a fixed slab of 17 mm, called
    // bounded at 1.00 when a push back met the slab): where it was and no
    // longer is, the carrier's top should show, and the floor shows instead.
    const model::Arc* target_arc = SupportArc(&m, target);
    const std::string carrier_id = target_arc ? target_arc->parent : "";
    const model::Node* carrier_node = m.FindNode(carrier_id);
    auto still_since_scan = [&](const std::string& id) {
      const model::Node* cn = m.FindNode(id);
      if (!cn) return false;
      const Eigen::Vector2d c = cn->centroid.head<2>();
      const Motion2& mo = since_scan[id];
      return (motion::Apply(mo, c) - c).norm() < kStillCarrierM &&
             std::abs(mo.theta) < kStillCarrierRad;
    };
    const auto child_scanned_at =
        parent != model::kFloorId && carrier_node &&
                carrier_node->kind == model::NodeKind::kObject && still_since_scan(carrier_id) &&
                carrier_node->top_height - carrier_node->bbox_min.z() > 2 * o.left_behind.part_min_m
            ? look_under_where()
            : std::nullopt;
    // Only a child that reached its carrier's outline where the scan saw it
    // can have had its lower part given to the carrier.
    auto reaches_outline = [&](const Polygon2& fp) {
      int on = 0;
      for (const auto& p : fp) on += DistanceToOutline(carrier_node->footprint, p) <= kOnOutlineM;
      return on >= 2;
    };
    // The child takes back the lower part the scan gave its carrier where it
    // stood (`was`), and stands beside the carrier; `why` says what showed it.
    auto give_lower_part_back = [&](const Polygon2& was, const std::string& why) {
      if (!learn::TakeLowerPart(&m, target, was).ok()) return;
      state[target] = ArcState{};
      state[target].failure =
          "its pushes so far were against " + carrier_id + ": to be pushed afresh";
      left_behind_note = why + ": its lower part was not " + carrier_id +
                         "'s; it stands beside it, on " + SupportArc(&m, target)->parent;
    };
    if (child_scanned_at && reaches_outline(*child_scanned_at)) {
      Stopwatch look_watch(&timing.look_under_s);
      ++out.looks_under;
      top_after();
      const model::Node* n = m.FindNode(target);
      const learn::UnderChild under =
          top_after_image ? learn::LookUnderChild(*top_after_image, *child_scanned_at, n->footprint,
                                                  carrier_node->footprint, carrier_node->top_height,
                                                  others_than(target, carrier_id), o.left_behind)
                          : learn::UnderChild{};
      const int seen_there = under.below + under.on_top;
      if (under.below >= o.left_behind.min_returns && under.below >= kFloorUnderShare * seen_there)
        give_lower_part_back(
            *child_scanned_at,
            Fmt("where it was, %d of %d range returns lay below ", under.below, seen_there) +
                carrier_id + "'s top");
    }
    // A child whose footprint, by its marks, now lies wholly beside its
    // carrier's, and which reached the carrier's outline where the scan saw
    // it, was flush beside it (random-668: a free box flush beside a low
    // bounded one, its lower part given to the low one at the scan, went
    // 50 mm off it at 90% of the finger's speed, and stayed free on it at
    // 1.00; the low box had moved, so no look under it could tell). Its lower
    // part is given back, as above. (A child that did not reach the outline
    // may be on a carrier the scan saw only partly: random-44, a free box on
    // a rail disc, pushed 34 mm past the disc's footprint as the scan saw it.)
    if (carrier_node && carrier_node->kind == model::NodeKind::kObject &&
        target_seen != seen.end() && target_seen->second.motion &&
        target_seen->second.before.size() >= 2 && !outline_sigma.count(target) &&
        !outline_sigma.count(carrier_id) && split_pieces.empty() &&
        SupportArc(&m, target)->parent == carrier_id) {
      const model::Node* n = m.FindNode(target);
      const double apart = decompose::ConvexDistance(n->footprint, carrier_node->footprint);
      if (apart > kOffCarrierM) {
        // Where it stood on the carrier at the scan, where the carrier is now.
        const Polygon2 stood = learn::MovePolygon(
            learn::MovePolygon(n->footprint, motion::Inverse(since_scan[target])),
            since_scan[carrier_id]);
        if (reaches_outline(stood))
          give_lower_part_back(stood, Fmt("it went %.0f mm clear of ", apart * 1e3) + carrier_id +
                                          ", which could not hold it there");
      }
    }

    // Classify each arc that got evidence (and, by_this_push false, one
    // whose evidence was read anew).
    auto classify_arc = [&](const std::string& id, bool by_this_push) {
      ArcState& as = state[id];
      model::Arc* a = SupportArc(&m, id);
      model::Node* n = NodeOf(&m, id);
      const Motion2 par_now = since_scan[a->parent];
      learn::ChildShape shape;
      shape.centroid = motion::Apply(motion::Inverse(par_now), n->centroid.head<2>());
      shape.round = learn::IsRound(n->footprint);
      shape.may_be_round = !shape.round && learn::MayBeRound(n->footprint);
      shape.top_seen = n->markers.size() >= 2;
      shape.may_be_two = MayBeTwo(n);
      shape.friction_radius_m = MeanDistanceFromCentroid(n->footprint);
      shape.on_carrier = a->parent != model::kFloorId;
      learn::ClassifyOptions co = o.classify;
      co.sigma_m = sigma_res;
      const learn::Verdict waiting = as.verdict;
      as.verdict = paper ? learn::ClassifyPaper(as.observations, shape, co)
                         : learn::ClassifyByModelSelection(as.observations, shape, co);
      // A push on it that lost its motion, or its carrier's, tells nothing,
      // and settles nothing it was to settle: the earlier pushes alone, read
      // against a carrier that moved unseen, seem to say more than they did
      // (random-620: a check back through the centroid hid the carrier's
      // marks, and the first slide alone then read free at 0.91). It is
      // pushed again, once.
      const bool lost = by_this_push && id == target && !as.failure.empty() &&
                        !as.observations.empty() && as.observations.back().before.empty();
      const bool kept_waiting = lost && !waiting.settled && waiting.usable_pushes > 0;
      if (kept_waiting) {
        as.verdict = waiting;
        if (++as.failed_pushes >= 2) as.given_up = true;
      }
      if (!as.verdict.settled && as.verdict.next == learn::NextPush::kNone) as.given_up = true;
      model::Constraint c = as.verdict.constraint;
      if (kept_waiting)
        c.reason = (c.reason ? *c.reason + "; " : std::string()) + "that push told nothing (" +
                   as.failure +
                   (as.given_up ? "): twice, so it is not made again" : "): made again");
      c.direction = Rotate(par_now.theta, c.direction);
      c.center = motion::Apply(par_now, c.center);
      if (!as.failure.empty() && !as.verdict.settled && !as.verdict.stands_unchecked)
        c.reason = as.failure;
      if (c.type == ConstraintType::kBounded && !as.bounded_by.empty())
        c.reason = (c.reason ? *c.reason + "; " : std::string()) + "its limit towards " +
                   as.bounded_by + " is where " + as.bounded_by + " stands";
      // Friction x weight from the quasi-static force of a free slide.
      if (!by_this_push) c.friction_weight_n = a->constraint.friction_weight_n;  // its own push's
      if ((c.type == ConstraintType::kFree || c.type == ConstraintType::kBounded) && id == target &&
          by_this_push && !pushed.value->blocked) {
        if (auto f = friction_from_work ? friction_from_work : SlidingForce(*pushed.value)) {
          c.friction_weight_n = *f;
          n->mass = *f / (o.assumed_friction * 9.81);
          const std::string note =
              Fmt("mass is an estimate: friction x weight %.3f N over an assumed friction %.2f", *f,
                  o.assumed_friction);
          c.reason = c.reason ? *c.reason + "; " + note : note;
        }
      }
      a->constraint = c;
      outcome << id << ": " << ToString(c.type) << (as.verdict.settled ? "" : " (not settled)")
              << Fmt(" confidence %.2f", c.confidence);
      if (!as.observations.empty() && as.observations.back().end_speed_ratio < 1.0)
        outcome << Fmt(" end speed %.0f%% of the finger's",
                       100 * as.observations.back().end_speed_ratio);
      if (!paper && as.verdict.usable_pushes > 0)
        outcome << Fmt(" (BIC fixed %.0f rail %.0f", as.verdict.bic[0], as.verdict.bic[1])
                << Fmt(" axis %.0f free %.0f)", as.verdict.bic[2], as.verdict.bic[3]);
      outcome << (c.reason ? " - " + *c.reason : "") << "; ";
    };
    for (const auto& id : evidence_for) classify_arc(id, true);
    // A stop put on a neighbour it pushed ahead, which has now proved free:
    // nothing of the neighbour's held it, and the stop was its own (random-512:
    // a bounded box pushed a free one 19 mm to its stop, and was free at 0.85
    // until the free one's own push).
    for (auto& [id, as] : state) {
      bool read_anew = false;
      for (auto it = as.pushed_ahead.begin(); it != as.pushed_ahead.end();) {
        const auto nb = state.find(it->neighbour);
        const bool free_now = nb != state.end() && nb->second.verdict.settled &&
                              nb->second.verdict.constraint.type == ConstraintType::kFree;
        if (!free_now || it->observation >= as.observations.size()) {
          ++it;
          continue;
        }
        learn::PushObservation& ob = as.observations[it->observation];
        ob.blocked = true;
        ob.end_speed_ratio = it->end_speed_ratio;
        ob.end_heading_rad = it->end_heading_rad;
        ob.stopped_by_neighbour = false;
        if (as.failure.rfind("stopped against ", 0) == 0) as.failure.clear();
        mark_notes.push_back(it->neighbour +
                             Fmt(", which went %.1f mm ahead of ", it->went_m * 1e3) + id +
                             " to the force limit, is free: the stop was " + id + "'s own");
        it = as.pushed_ahead.erase(it);
        read_anew = true;
      }
      if (read_anew && SupportArc(&m, id) && NodeOf(&m, id)) classify_arc(id, false);
    }
    for (const auto& note : mark_notes) {
      outcome << note << "; ";
    }
    if (!left_behind_note.empty()) outcome << left_behind_note << "; ";
    log.outcome = outcome.str();
    log.range_images = std::move(range_images);
    for (const auto& b : bodies) {
      auto it = seen.find(b.id);
      log.fitted.push_back(it != seen.end() ? it->second.motion : std::nullopt);
    }
    if (keep_frames) log.frames = std::move(frames);
    out.pushes.push_back(std::move(log));
  }
  // Two or more marks beyond what one object carries: the scan may have
  // merged two. (A second object shows itself by two marks of its own, the
  // fewest that a motion fit and a split need, so one extra mark cannot
  // split a node; over seeds 1-240 and 361-600 at 1x and 3x, 172 final nodes
  // had 5 marks and 26 had 6 or more.) Marks within reach of another
  // object's footprint may be that object's, given to this node by the scan
  // (the desk's: two of the saucer's rim marks), and are not counted. Its
  // carrier is such an object too, so a child is never taken for two: the
  // scan also gives a child its carrier's marks seen past its edge, and with
  // the carrier left out random-190's child (6 marks, 2 its carrier's) cost
  // a push on seeds 1-240 where no merged child gained an arc.
  bool MayBeTwo(const model::Node* n) const {
    if (!n || o.marks_per_object <= 0) return false;
    std::size_t own = 0;
    for (const auto& mk : n->markers) {
      const Polygon2 at{mk.head<2>()};
      bool near_other = false;
      for (const auto& other : out.model.nodes)
        near_other =
            near_other || (other.kind == model::NodeKind::kObject && other.id != n->id &&
                           other.footprint.size() >= 3 &&
                           decompose::ConvexDistance(other.footprint, at) <= kMarkNearOtherM);
      own += !near_other;
    }
    return own >= static_cast<std::size_t>(o.marks_per_object) + 2;
  }
  model::Model Settled() const {
    model::Model m = out.model;
    std::map<std::string, ArcState> state_copy = state;
    // What is not settled stays unknown, with the reason.
    bool all = true;
    for (auto& a : m.arcs) {
      if (a.kind != model::ArcKind::kSupport) continue;
      const ArcState& st = state_copy[a.child];
      if (st.verdict.settled) continue;
      if (st.verdict.constraint.type == ConstraintType::kBounded) {
        a.constraint.reason = "bounded: limits are the offsets seen so far, not every side reached";
        continue;  // the class is known; only its extent is partly seen
      }
      if (st.verdict.stands_unchecked) {  // as it was before the check push
        const std::string why = !st.failure.empty() ? st.failure
                                : st.pushes >= o.push_budget_per_object
                                    ? "the push budget was spent"
                                    : "none was made";
        a.constraint.reason = a.constraint.reason.value_or("") + "; that push: " + why;
        continue;
      }
      all = false;
      std::string r =
          st.failure.empty() ? st.verdict.constraint.reason.value_or("not pushed") : st.failure;
      if (st.pushes >= o.push_budget_per_object)
        r = "push budget spent (" + std::to_string(st.pushes) + " pushes): " + r;
      a.constraint = model::Constraint{};
      a.constraint.type = ConstraintType::kUnknown;
      a.constraint.reason = r;
    }
    m.complete = all;
    return m;
  }
};

Exploration::Exploration(Devices devices, scan::ScanOutput scan, const ExploreJobOptions& options)
    : impl_(std::make_unique<Impl>(devices, options)) {
  impl_->out.scan = std::move(scan);
  impl_->out.model = impl_->out.scan.model;
}

Exploration::~Exploration() = default;

std::string Exploration::Next() { return impl_->NextTarget(); }

Result<model::Model> Exploration::Push(const std::string& object,
                                       const std::optional<ManualPush>& manual,
                                       const Progress& progress) {
  using R = Result<model::Model>;
  Impl& x = *impl_;
  const model::Node* n = x.out.model.FindNode(object);
  if (!n || n->kind != model::NodeKind::kObject) {
    std::string ids;
    for (const auto& node : x.out.model.nodes)
      if (node.kind == model::NodeKind::kObject) ids += (ids.empty() ? "" : ", ") + node.id;
    return R::Fail("push: no object \"" + object + "\" in the model (objects: " + ids + ")");
  }
  if (manual && manual->direction &&
      !(manual->direction->allFinite() && manual->direction->norm() > 1e-9))
    return R::Fail("push: the direction must be finite and not zero");
  if (manual && manual->start && !manual->start->allFinite())
    return R::Fail("push: the point must be finite");
  x.progress = progress;
  const std::size_t before = x.out.pushes.size();
  x.state[object].given_up = false;
  x.PushOnce(object, manual);
  if (x.out.pushes.size() == before) {
    const std::string why = x.state[object].failure;
    return R::Fail("push: " + (why.empty() ? std::string("no push was made") : why));
  }
  return R::Ok(x.Settled());
}

model::Model Exploration::Model() const { return impl_->Settled(); }
const ExploreOutput& Exploration::output() const { return impl_->out; }

Result<ExploreOutput> RunExplore(Devices d, const std::string& scene_name,
                                 const ExploreJobOptions& o, const Progress& progress,
                                 bool keep_frames,
                                 const std::function<void(const model::Model&)>& on_model) {
  using R = Result<ExploreOutput>;
  std::string why;
  if (!o.IsValid(&why)) return R::Fail("explore: options: " + why);
  double scan_s = 0;
  std::optional<Stopwatch> scan_watch(std::in_place, &scan_s);
  auto scanned = RunScan(d, scene_name, o.scan, [&](double f, const std::string& s) {
    if (progress) progress(0.25 * f, s);
  });
  scan_watch.reset();
  if (!scanned.ok()) return R::Fail("explore: " + scanned.error);
  Exploration e(d, std::move(*scanned.value), o);
  Exploration::Impl& x = *e.impl_;
  x.out.timings.scan_s = scan_s;
  x.keep_frames = keep_frames;
  x.progress = progress;
  x.reported = 0.25;
  for (std::string target = x.NextTarget(); !target.empty(); target = x.NextTarget()) {
    const std::size_t before = x.out.pushes.size();
    x.PushOnce(target, std::nullopt);
    if (on_model && x.out.pushes.size() > before) on_model(x.out.model);
  }
  x.out.model = x.Settled();
  x.out.mark_sigma_m = x.sigma_mark();
  try {
    model::ValidateModel(x.out.model, "explore");
  } catch (const FormatError& ex) {
    return R::Fail(std::string("explore: internal error, the model breaks a rule: ") + ex.what());
  }
  x.report(1.0,
           std::string("explore done: ") + std::to_string(x.total_pushes) + " pushes, " +
               (x.out.model.complete ? "every support arc settled" : "some arcs still unknown"));
  return R::Ok(std::move(x.out));
}

std::vector<std::string> WritePushPictures(const ExploreOutput& out, const std::string& dir) {
  std::vector<std::string> files;
  for (std::size_t k = 0; k < out.pushes.size(); ++k) {
    const PushLog& p = out.pushes[k];
    if (p.frames.empty()) continue;
    std::vector<track::PushPictureBody> bodies;
    for (std::size_t b = 0; b < p.bodies.size(); ++b)
      bodies.push_back({&p.bodies[b], &p.tracks.bodies[b], p.centroids[b], p.fitted[b]});
    char name[64];
    std::snprintf(name, sizeof name, "push-%02zu-%s.png", k + 1, p.object.c_str());
    const std::string path = dir + "/" + name;
    track::WritePushPicture(p.frames, bodies, p.plan.start, p.plan.direction,
                            "push " + std::to_string(k + 1) + ": " + p.object, path);
    files.push_back(path);
  }
  return files;
}

}  // namespace hv::jobs
