#include "solver/learn/classify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <ceres/ceres.h>

#include "solver/motion/angle_manifold.h"

namespace hv::learn {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHuberA = 3.0;  // sigmas where the loss turns linear
enum Model { kFixedM = 0, kRailM = 1, kAxisM = 2, kFreeM = 3 };

// Huber on a squared residual in sigmas (as ceres::HuberLoss applies it).
double Rho(double s) {
  return s <= kHuberA * kHuberA ? s : 2 * kHuberA * std::sqrt(s) - kHuberA * kHuberA;
}

std::string Vec(const Eigen::Vector2d& v) {
  std::ostringstream os;
  os.precision(3);
  os << "(" << v.x() << ", " << v.y() << ")";
  return os.str();
}

// Angle between the lines of two directions, [0, pi/2].
double LineAngle(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double c = std::abs(a.normalized().dot(b.normalized()));
  return std::acos(std::min(1.0, c));
}

// Adds `why` to the reasons a verdict gives.
void AddReason(model::Constraint* k, const std::string& why) {
  k->reason = (k->reason ? *k->reason + "; " : std::string()) + why;
}

std::vector<const PushObservation*> UsablePushes(const std::vector<PushObservation>& pushes,
                                                 int min_marks) {
  std::vector<const PushObservation*> out;
  for (const auto& p : pushes)
    if (p.touched && static_cast<int>(p.before.size()) >= min_marks &&
        p.before.size() == p.after.size())
      out.push_back(&p);
  return out;
}

double MaxDirectionSpread(const std::vector<const PushObservation*>& u) {
  double best = 0;
  for (std::size_t i = 0; i < u.size(); ++i)
    for (std::size_t j = i + 1; j < u.size(); ++j)
      best = std::max(best, LineAngle(u[i]->direction, u[j]->direction));
  return best;
}

// --- The four motion models, fitted over all pushes -----------------------

struct RailResidual {
  RailResidual(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double sigma)
      : p_(p), q_(q), k_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* phi, const T* s, T* r) const {
    r[0] = (p_.x() + s[0] * cos(phi[0]) - q_.x()) * k_;
    r[1] = (p_.y() + s[0] * sin(phi[0]) - q_.y()) * k_;
    return true;
  }
  Eigen::Vector2d p_, q_;
  double k_;
};

struct AxisResidual {
  AxisResidual(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double sigma)
      : p_(p), q_(q), k_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* c, const T* theta, T* r) const {
    const T cs = cos(theta[0]), sn = sin(theta[0]);
    const T dx = p_.x() - c[0], dy = p_.y() - c[1];
    r[0] = (cs * dx - sn * dy + c[0] - q_.x()) * k_;
    r[1] = (sn * dx + cs * dy + c[1] - q_.y()) * k_;
    return true;
  }
  Eigen::Vector2d p_, q_;
  double k_;
};

struct CenterPrior {
  CenterPrior(const Eigen::Vector2d& c0, double sigma) : c0_(c0), k_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* c, T* r) const {
    r[0] = (c[0] - c0_.x()) * k_;
    r[1] = (c[1] - c0_.y()) * k_;
    return true;
  }
  Eigen::Vector2d c0_;
  double k_;
};

void Solve(ceres::Problem* problem) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 100;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
}

struct Fits {
  std::array<double, 4> chi2{kInf, kInf, kInf, kInf};
  std::array<int, 4> k{0, 0, 0, 0};
  int n = 0;
  double rail_phi = 0;
  std::vector<double> rail_s;
  Eigen::Vector2d axis_c = Eigen::Vector2d::Zero();
  std::vector<double> axis_theta;
  std::vector<model::Motion2> free_motion;
};

// How near the centroid a steady turning centre must lie, in friction radii:
// a free body's, under a finger with no grip, lies at c^2/d with d at most 2c.
constexpr double kPinWithinFrictionRadii = 0.5;

// The point a push turned the body about, where that point was seen to stay
// put: turned by `axis_steady_turn_rad` or more while its turning centre
// wandered by at most `axis_steady_pivot_m` from the first frame on, within
// half a friction radius of the centroid. Pushed with grip, a free body's
// turning centre moves as the finger slides along its face (2 mm or more in
// every free push over 120 random scenes at 1x and 3x). Pushed along its face
// normal by a finger with no grip, it may stay put, but at c^2/d from the
// centroid (c the friction radius, d the force's arm, at most 2c): 1.05 c or
// more in the 13 such pushes measured. The scan's centroid may miss a true pin
// by several mm under a covered top (random-117: 6 mm, a quarter of c). The
// push that turned the most tells.
std::optional<Eigen::Vector2d> PivotCentre(const std::vector<const PushObservation*>& u,
                                           const std::vector<model::Motion2>& motions,
                                           const ChildShape& shape, const ClassifyOptions& o) {
  std::optional<Eigen::Vector2d> best;
  if (!(shape.friction_radius_m > 0)) return best;
  double turned = 0;
  for (std::size_t k = 0; k < u.size() && k < motions.size(); ++k) {
    const double theta = std::abs(motions[k].theta);
    if (!u[k]->pivot_drift_m || *u[k]->pivot_drift_m > o.axis_steady_pivot_m ||
        theta < o.axis_steady_turn_rad || theta <= turned)
      continue;
    const auto pin = motion::FixedPoint(motions[k]);
    if (pin && (*pin - shape.centroid).norm() <= kPinWithinFrictionRadii * shape.friction_radius_m)
      best = pin, turned = theta;
  }
  return best;
}

Fits FitAll(const std::vector<const PushObservation*>& u, const ChildShape& shape,
            const ClassifyOptions& o) {
  Fits f;
  const int K = static_cast<int>(u.size());
  // Each push's residual noise: the mark noise and the scale error of its motion.
  std::vector<double> sig(K), var(K);
  for (int k = 0; k < K; ++k) {
    var[k] = o.sigma_m * o.sigma_m + std::pow(o.scale_error * u[k]->world_motion_m, 2) +
             u[k]->extra_sigma_m * u[k]->extra_sigma_m;
    sig[k] = std::sqrt(var[k]);
  }
  for (const auto* p : u) f.n += 2 * static_cast<int>(p->before.size());

  // fixed
  f.chi2[kFixedM] = 0;
  for (int k = 0; k < K; ++k)
    for (std::size_t i = 0; i < u[k]->before.size(); ++i)
      f.chi2[kFixedM] += Rho((u[k]->after[i] - u[k]->before[i]).squaredNorm() / var[k]);

  // free: one robust rigid fit per push
  f.chi2[kFreeM] = 0;
  for (int k = 0; k < K; ++k) {
    const PushObservation* p = u[k];
    motion::RobustFitOptions ro;
    ro.sigma_m = sig[k];
    auto fit = motion::FitRobust(p->before, p->after, ro);
    model::Motion2 m = fit.ok() ? fit.value->motion : model::Motion2{};
    f.free_motion.push_back(m);
    for (std::size_t i = 0; i < p->before.size(); ++i)
      f.chi2[kFreeM] += Rho((motion::Apply(m, p->before[i]) - p->after[i]).squaredNorm() / var[k]);
  }
  f.k[kFreeM] = 3 * K;

  // rail: one shared direction, one offset per push
  {
    Eigen::Vector2d biggest = Eigen::Vector2d::Zero();
    std::vector<Eigen::Vector2d> mean(K, Eigen::Vector2d::Zero());
    for (int k = 0; k < K; ++k) {
      for (std::size_t i = 0; i < u[k]->before.size(); ++i)
        mean[k] += u[k]->after[i] - u[k]->before[i];
      mean[k] /= static_cast<double>(u[k]->before.size());
      if (mean[k].norm() > biggest.norm()) biggest = mean[k];
    }
    double phi = biggest.norm() > 0 ? std::atan2(biggest.y(), biggest.x()) : 0.0;
    const Eigen::Vector2d u0(std::cos(phi), std::sin(phi));
    std::vector<double> s(K);
    for (int k = 0; k < K; ++k) s[k] = u0.dot(mean[k]);
    ceres::Problem problem;
    for (int k = 0; k < K; ++k)
      for (std::size_t i = 0; i < u[k]->before.size(); ++i)
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RailResidual, 2, 1, 1>(
                                     new RailResidual(u[k]->before[i], u[k]->after[i], sig[k])),
                                 new ceres::HuberLoss(kHuberA), &phi, &s[k]);
    problem.SetManifold(&phi, new motion::AngleManifold);
    Solve(&problem);
    const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
    f.chi2[kRailM] = 0;
    for (int k = 0; k < K; ++k)
      for (std::size_t i = 0; i < u[k]->before.size(); ++i)
        f.chi2[kRailM] +=
            Rho((u[k]->before[i] + s[k] * dir - u[k]->after[i]).squaredNorm() / var[k]);
    f.k[kRailM] = 1 + K;
    f.rail_phi = phi;
    f.rail_s = s;
  }

  // axis: one shared centre near the centroid, one angle per push. Its
  // centre is known a priori, so it adds no free parameter, which is fair
  // only once the object visibly turned: an object that did not turn has no
  // centre to speak of, and is not an axis candidate.
  bool turned = false;
  for (int k = 0; k < K; ++k) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : u[k]->before) mean += p / static_cast<double>(u[k]->before.size());
    double spread = 0;
    for (const auto& p : u[k]->before) spread += (p - mean).squaredNorm();
    const double sigma_theta = sig[k] / std::sqrt(std::max(spread, 1e-12));
    turned = turned || std::abs(f.free_motion[k].theta) > o.turn_sigmas * sigma_theta;
  }
  // An axis turns about one fixed point from its first frame on; an object
  // whose turning centre wandered during a push slid too (a bounded one that
  // reached its stop and then turned about its centroid looks, before and
  // after, like an axis: random-7, 14 mm of wander).
  const bool wandered = std::any_of(u.begin(), u.end(), [&](const PushObservation* p) {
    return p->pivot_drift_m && *p->pivot_drift_m > o.axis_pivot_drift_m;
  });
  if (turned && !wandered) {
    // Where the centre is expected: the centroid, unless a push turned the
    // body well about one point that stayed put (PivotCentre).
    const Eigen::Vector2d expected =
        PivotCentre(u, f.free_motion, shape, o).value_or(shape.centroid);
    double c[2] = {expected.x(), expected.y()};
    std::vector<double> th(K);
    for (int k = 0; k < K; ++k) th[k] = f.free_motion[k].theta;
    ceres::Problem problem;
    for (int k = 0; k < K; ++k)
      for (std::size_t i = 0; i < u[k]->before.size(); ++i)
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AxisResidual, 2, 2, 1>(
                                     new AxisResidual(u[k]->before[i], u[k]->after[i], sig[k])),
                                 new ceres::HuberLoss(kHuberA), c, &th[k]);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CenterPrior, 2, 2>(
                                 new CenterPrior(expected, o.axis_center_sigma_m)),
                             nullptr, c);
    for (int k = 0; k < K; ++k) problem.SetManifold(&th[k], new motion::AngleManifold);
    Solve(&problem);
    const Eigen::Vector2d cc(c[0], c[1]);
    f.chi2[kAxisM] =
        (cc - expected).squaredNorm() / (o.axis_center_sigma_m * o.axis_center_sigma_m);
    for (int k = 0; k < K; ++k) {
      const Eigen::Rotation2Dd R(th[k]);
      for (std::size_t i = 0; i < u[k]->before.size(); ++i)
        f.chi2[kAxisM] +=
            Rho((R * (u[k]->before[i] - cc) + cc - u[k]->after[i]).squaredNorm() / var[k]);
    }
    f.k[kAxisM] = K;
    f.axis_c = cc;
    f.axis_theta = th;
  }
  return f;
}

// --- Settling rules shared by both classifiers ----------------------------

// How a push with a moment ended, in units of the body's friction radius c:
// sqrt(s (1 - s)) / w, which is c or more for a free body that turns away
// under the finger and towards 0 for one whose centroid a bound holds
// (ClassifyOptions::free_turn_radius_ratio). nullopt where it cannot tell.
std::optional<double> EndTurnRadius(const PushObservation& p, const ChildShape& shape,
                                    const ClassifyOptions& o) {
  // An outline's end speed is the contact point's and its turn is not known
  // frame by frame; a covered footprint's friction radius is a guess.
  if (p.through_centroid || p.outline_tracked || !p.turn_seen || !shape.top_seen ||
      !(shape.friction_radius_m > 0) || !(p.end_turn_per_m >= o.min_end_turn_per_m))
    return std::nullopt;
  const double s = std::clamp(p.end_speed_ratio, 0.0, 1.0);
  return std::sqrt(s * (1 - s)) / p.end_turn_per_m / shape.friction_radius_m;
}

// Whether a push with a moment that slowed down ended the way a free body
// turns away under the finger.
bool TurnedAwayFreely(const PushObservation& p, const ChildShape& shape, const ClassifyOptions& o) {
  const auto radius = EndTurnRadius(p, shape, o);
  if (!(o.free_turn_radius_ratio > 0) || !radius || *radius <= o.free_turn_radius_ratio)
    return false;
  // Only the finger's friction turns a disk, held or not; a free one's
  // centroid follows the normal at the contact, a held one's stays put.
  const double s = std::clamp(p.end_speed_ratio, 0.0, 1.0);
  return !shape.round ||
         (p.end_contact_cos && s >= o.round_follow_ratio * std::max(0.0, *p.end_contact_cos));
}

// Whether it turned about a centroid that something held.
bool TurnedWhileHeld(const PushObservation& p, const ChildShape& shape, const ClassifyOptions& o) {
  const auto radius = EndTurnRadius(p, shape, o);
  return radius && p.end_speed_ratio < o.doubtful_ratio && *radius < o.held_turn_radius_ratio;
}

// Whether its centroid went off to the side of the push, as a free body
// cannot: held along the push, it slid along a bound.
bool WentAside(const PushObservation& p, const ClassifyOptions& o) {
  return !p.through_centroid && !p.outline_tracked && p.end_heading_rad &&
         *p.end_heading_rad > o.free_heading_max_rad;
}

// A heading in whole degrees, for reasons.
std::string Degrees(double rad) {
  return std::to_string(static_cast<int>(std::lround(rad * 180 / M_PI)));
}

// No force a finger exerts points farther than this from its way: it does
// work on what it pushes.
constexpr double kFingerForceMaxRad = M_PI / 2;

// Whether a push's stop was seen only in its centroid's going aside (not the
// force limit, not a stall).
bool WentAsideOnly(const PushObservation& p, const ClassifyOptions& o) {
  return WentAside(p, o) && !p.blocked && !(p.end_speed_ratio < o.stall_ratio);
}

// Two pushes closer than this (cosine) in direction go the same way.
constexpr double kSameWayCos = 0.7;

// A push through the centroid that passed or ended more than
// `off_centre_arm_ratio` friction radii beside it, or whose end was not seen:
// it had a moment, and a free body turns and slows as one held does.
bool StoppedBesideCentroid(const PushObservation& p, const ChildShape& shape,
                           const ClassifyOptions& o) {
  if (p.blocked || !p.through_centroid || !(shape.friction_radius_m > 0)) return false;
  return !p.end_arm_m ||
         std::max(p.moment_arm_m, *p.end_arm_m) > o.off_centre_arm_ratio * shape.friction_radius_m;
}

// Caps a bound whose every stop is one a free body could also have made at
// the weakest kind among them, and says why:
//  - a push through the centroid that passed or ended beside it, or whose
//    end was not seen: it had a moment, and a free body turns and slows;
//  - one whose centroid went off the finger's way (but not beyond 90
//    degrees): it met a face oblique to the finger, beyond its grip, and the
//    force missed the centroid (random-100 at 3x under a finger with no grip:
//    35 degrees, 25% of the finger, bounded at 1.00);
//  - a push with a moment whose centroid went off at 90 degrees or less: a
//    free body goes so only by the finger's grip (random-90 and random-97 at
//    3x under a finger with no grip: 78 and 81 degrees, bounded at 1.00).
void CapStopsAFreeBodyCouldMake(const std::vector<const PushObservation*>& stops,
                                const ChildShape& shape, const ClassifyOptions& o,
                                model::Constraint* k) {
  auto off_centre = [&](const PushObservation* p) { return StoppedBesideCentroid(*p, shape, o); };
  auto off_line = [&](const PushObservation* p) {
    return !p->blocked && p->through_centroid && p->end_heading_rad &&
           *p->end_heading_rad > o.off_line_heading_rad &&
           *p->end_heading_rad <= kFingerForceMaxRad;
  };
  auto aside_within_reach = [&](const PushObservation* p) {
    return WentAsideOnly(*p, o) && !TurnedWhileHeld(*p, shape, o) &&
           *p->end_heading_rad <= kFingerForceMaxRad;
  };
  if (!std::all_of(stops.begin(), stops.end(), [&](const PushObservation* p) {
        return off_centre(p) || off_line(p) || aside_within_reach(p);
      }))
    return;
  const auto beside = std::find_if(stops.begin(), stops.end(), off_centre);
  const auto aside = std::find_if(stops.begin(), stops.end(), aside_within_reach);
  const auto oblique = std::find_if(stops.begin(), stops.end(), [&](const PushObservation* p) {
    return off_line(p) && !off_centre(p);
  });
  double limit = 1.0;
  if (beside != stops.end() || oblique != stops.end())
    limit = std::min(limit, o.off_centre_stop_confidence);
  if (aside != stops.end()) limit = std::min(limit, o.aside_stop_confidence);
  if (!(k->confidence > limit)) return;
  k->confidence = limit;
  std::string& why = *k->reason;
  if (beside != stops.end()) {
    const PushObservation* p = *beside;
    char buf[200];
    if (!p->end_arm_m)
      std::snprintf(buf, sizeof buf,
                    "; stopped in a push through its centroid whose end was not seen, where a "
                    "free body that turned off the finger slows too");
    else if (p->moment_arm_m >= *p->end_arm_m)
      std::snprintf(buf, sizeof buf,
                    "; stopped when pushed %.1f mm beside its centroid, where a free body turns "
                    "and slows too",
                    p->moment_arm_m * 1e3);
    else
      std::snprintf(buf, sizeof buf,
                    "; stopped in a push through its centroid that ended %.1f mm beside it (it "
                    "turned under the finger), where a free body turns and slows too",
                    *p->end_arm_m * 1e3);
    why += buf;
  }
  if (oblique != stops.end())
    why += "; stopped in a push through its centroid whose centroid went off at " +
           Degrees(*(*oblique)->end_heading_rad) +
           " degrees: a face oblique to the finger, whose force missed the centroid";
  if (aside != stops.end())
    why += "; under 90 degrees, which a free body pushed by a finger with no grip also reaches";
}

// A push that slid a body less than this (some 200 sigmas of a mark) may have
// passed it by: it tells nothing of the line it slides along.
constexpr double kTellingSlideM = 0.001;

// Where the child's centroid was after each usable push, relative to where it
// is now (the last), going back through each push's motion.
std::vector<Eigen::Vector2d> CentroidOffsets(const std::vector<model::Motion2>& motions,
                                             const Eigen::Vector2d& now) {
  std::vector<Eigen::Vector2d> at(motions.size() + 1);
  at.back() = now;
  for (std::size_t k = motions.size(); k-- > 0;)
    at[k] = motion::Apply(motion::Inverse(motions[k]), at[k + 1]);
  for (auto& a : at) a -= now;
  return at;
}

struct Classified {
  ConstraintType type = ConstraintType::kUnknown;
  double confidence = 0;
  std::vector<model::Motion2> motions;  // per usable push
  Eigen::Vector2d rail_dir{1, 0};
  Eigen::Vector2d axis_center = Eigen::Vector2d::Zero();
  /// The free fit's chi-square per degree of freedom (0: not fitted).
  double misfit = 0;
  /// How much worse the axis fit's BIC is than the free fit's (inf: none).
  double axis_over_free_bic = kInf;
};

Verdict SettleSeen(const Classified& c, const std::vector<const PushObservation*>& u,
                   const ChildShape& shape, const ClassifyOptions& o) {
  Verdict v;
  v.usable_pushes = static_cast<int>(u.size());
  model::Constraint& k = v.constraint;
  k.type = c.type;
  k.confidence = c.confidence;
  auto unsettled = [&](NextPush next, const std::string& why) {
    k.type = ConstraintType::kUnknown;
    k.confidence = 0;
    k.reason = why;
    v.settled = false;
    v.next = next;
    return v;
  };
  const Eigen::Vector2d last_dir = u.back()->direction;
  switch (c.type) {
    case ConstraintType::kFixed: {
      // Stillness that may be an axis the finger could not turn.
      const char* maybe_axis =
          shape.round ? "round and never turned: fixed, unless an axis the finger could not turn"
          : shape.may_be_round
              ? "nearly round and never turned: fixed, unless a round axis the finger could not "
                "turn"
          : !shape.top_seen
              ? "never turned, and its top is hidden, so it may be round: fixed, unless an axis "
                "the finger could not turn"
              : nullptr;
      // Round, followed by its outline alone, and the finger went on: it
      // turned on an axis, or the finger slid off it, and no image shows
      // which (the desk's cup with every mark hidden, once its saucer was
      // seen from the side, was fixed at 0.50).
      if (maybe_axis && std::none_of(u.begin(), u.end(), [](const PushObservation* p) {
            return p->own_turn_seen || p->blocked;
          }))
        return unsettled(NextPush::kNone,
                         "its centre stayed, but it is round and followed by its outline, which "
                         "shows no turn, and the finger went on: an axis, or fixed and the "
                         "finger slid off it");
      if (MaxDirectionSpread(u) < o.min_direction_change_rad) {
        // Held at the force limit with a moment, in one direction: only a
        // rail across that push stays so (Fig. 9's priority asks for another
        // direction; see ClassifyOptions::still_once_confidence).
        // A round one too: at the force limit the finger's friction would
        // have turned an axis (over seeds 1 to 240 and 361 to 600, of the
        // 229 bodies first held so, 224 were fixed, 3 rails across the push
        // and 1 an axis, random-84, fixed after a push the other way too).
        // Its verdict stays a guess's, as below. Not one whose top is hidden:
        // a covered carrier held so was a rail (random-8). Nor one that may
        // be two objects: a fixed box merged with a free one flush beside it
        // held where the finger met the fixed part (random-576, 592).
        const bool once =
            o.still_once_confidence > 0 && shape.top_seen && !shape.may_be_two &&
            std::all_of(u.begin(), u.end(), [](const PushObservation* p) { return p->blocked; }) &&
            std::any_of(u.begin(), u.end(), [&](const PushObservation* p) {
              return p->moment_arm_m >= o.still_once_min_arm_m;
            });
        if (!once)
          return unsettled(NextPush::kOtherDirection,
                           "did not move when pushed along " + Vec(last_dir) +
                               ": fixed, or a rail across that push; needs a push in another "
                               "direction" +
                               (shape.may_be_two ? std::string("; it carries more marks than one "
                                                               "object: it may be two, and the "
                                                               "push meets its other part")
                                                 : std::string()));
        k.confidence = std::min(k.confidence, o.still_once_confidence);
        k.reason = "did not move at the force limit when pushed along " + Vec(last_dir) +
                   " with a moment: fixed, unless a rail across that push (not pushed another "
                   "way)";
        if (maybe_axis) {
          k.confidence = std::min(k.confidence, o.round_fixed_confidence);
          *k.reason += std::string("; ") + maybe_axis;
        }
        break;
      }
      if (maybe_axis) {
        k.confidence = std::min(k.confidence, o.round_fixed_confidence);
        k.reason = maybe_axis;
      }
      break;
    }
    case ConstraintType::kRail: {
      k.direction = c.rail_dir.normalized();
      // Only a push that slid it or that it stood against tells a round rail
      // from a round free body: the finger may pass one by (random-26 under a
      // finger with no grip: it slid round a cylinder, which moved 0.1 mm).
      const auto at = CentroidOffsets(c.motions, shape.centroid);
      int telling = 0;
      double deviation = 0;
      for (std::size_t i = 0; i < u.size(); ++i) {
        if (!u[i]->blocked && (at[i + 1] - at[i]).norm() < kTellingSlideM) continue;
        ++telling;
        deviation = std::max(deviation, LineAngle(u[i]->direction, k.direction));
      }
      if (shape.round && telling < 2 && deviation < 10 * M_PI / 180)
        return unsettled(NextPush::kOtherDirection,
                         "slid straight along the push without turning: a rail, or a round free "
                         "object the finger could not turn; needs a push in another direction");
      const bool turn_unseen =
          std::any_of(u.begin(), u.end(), [](const PushObservation* p) { return !p->turn_seen; });
      if (turn_unseen && MaxDirectionSpread(u) < o.min_direction_change_rad)
        return unsettled(NextPush::kOtherDirection,
                         "slid along one line, and its turn could not be seen: a rail, or a free "
                         "object; needs a push in another direction");
      // A short slide leaves the direction uncertain: slide it along the rail.
      double longest = 0;
      for (const auto& mo : c.motions) longest = std::max(longest, mo.t.norm());
      double extra_sigma = 0;
      for (const auto* p : u) extra_sigma = std::max(extra_sigma, p->extra_sigma_m);
      const double direction_sigma = std::sqrt(2.0) * extra_sigma / std::max(longest, 1e-6);
      const auto along = std::count_if(
          u.begin(), u.end(), [](const PushObservation* p) { return p->through_centroid; });
      auto slide_along = [&] {
        v.next_direction = k.direction;
        for (const auto& mo : c.motions)
          if (mo.t.norm() == longest && mo.t.dot(k.direction) < 0) v.next_direction = -k.direction;
      };
      if (longest >= o.min_rail_travel_m && direction_sigma > o.rail_direction_sigma_rad &&
          along < 1) {
        // Back the way it came: a long slide that ended may have met the
        // rail's end, and the way back is at least as long.
        slide_along();
        v.next_direction = -v.next_direction;
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "slid %.1f mm without turning, seen by its outline (%.2f mm): a rail whose "
                      "direction is known to %.1f degrees; sliding it along to measure it better",
                      longest * 1e3, extra_sigma * 1e3, direction_sigma * 180 / M_PI);
        return unsettled(NextPush::kAlongRail, buf);
      }
      if (longest < o.min_rail_travel_m) {
        // Still short when slid along it both ways: a rail's ends cannot
        // both lie within that slide, unless the rail is shorter than it, and
        // that is held (random-91: 0.1 mm each way on an axis carrier,
        // random-4: 1.3 mm on an outline-tracked one, both fixed). A rail at
        // its end slides the other way (random-66 at 1x: 3.7 mm into its end,
        // 33 mm out of it).
        const PushObservation* last_along = nullptr;
        bool both_ways = false;
        for (const auto* p : u) {
          if (!p->through_centroid) continue;
          both_ways = both_ways || (last_along && p->direction.dot(last_along->direction) < -0.5);
          last_along = p;
        }
        char buf[200];
        // Pushed only along one line, it may be a rail across that line
        // that the finger pressed against its side, giving a little: the
        // short slides are then that give, not the rail's direction
        // (random-194, 390 and 1709 at 3x: rails pushed three times within 20
        // degrees of one line, each fixed at 0.80; of those pushed across too,
        // 3 of 4 were fixed).
        if (both_ways && MaxDirectionSpread(u) < o.min_direction_change_rad) {
          std::snprintf(buf, sizeof buf,
                        "slid at most %.1f mm without turning, both ways along one line: held, "
                        "or a rail across it; needs a push in another direction",
                        longest * 1e3);
          return unsettled(NextPush::kOtherDirection, buf);
        }
        if (both_ways) {
          k.type = ConstraintType::kFixed;
          k.direction = model::Constraint{}.direction;
          k.confidence = o.held_both_ways_confidence;  // not the rail's model weight
          std::snprintf(buf, sizeof buf,
                        "slid at most %.1f mm without turning, along one line both ways and "
                        "across it: held (a rail there would be shorter than that)",
                        longest * 1e3);
          k.reason = buf;
          break;
        }
        // Slid along it twice the same way and still short (a verdict made
        // before the rule above): at the end of a rail, or held by something.
        if (along >= 2) {
          std::snprintf(buf, sizeof buf,
                        "slid at most %.1f mm without turning, %d times along it: a rail at its "
                        "end, or held; its direction is not known",
                        longest * 1e3, static_cast<int>(along));
          return unsettled(NextPush::kNone, buf);
        }
        // Back out of the end it may have slid into; after a push along it,
        // the other way.
        slide_along();
        v.next_direction = last_along ? Eigen::Vector2d(-last_along->direction) : -v.next_direction;
        std::snprintf(buf, sizeof buf,
                      "slid only %.1f mm without turning: a rail; sliding it "
                      "along to measure its direction",
                      longest * 1e3);
        return unsettled(NextPush::kAlongRail, buf);
      }
      const auto off = CentroidOffsets(c.motions, shape.centroid);
      double lo = 0, hi = 0;
      for (const auto& d : off) {
        lo = std::min(lo, k.direction.dot(d));
        hi = std::max(hi, k.direction.dot(d));
      }
      k.rail_limits = Interval{lo, hi};
      k.reason = "rail limits are the offsets seen so far";
      break;
    }
    case ConstraintType::kAxis:
      k.center = c.axis_center;
      if ((k.center - shape.centroid).norm() > 2 * o.axis_center_sigma_m) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "it turned about a point %.1f mm from its scanned centroid: its centre",
                      (k.center - shape.centroid).norm() * 1e3);
        k.reason = buf;
      }
      break;
    case ConstraintType::kFree: {
      // Stopped: the force limit, or a push through the centroid that slowed
      // down (nothing turns it, so only a bound stops it). A push with a
      // moment that slowed proves nothing by itself: a free object turns away
      // and the finger slides along its side. It is checked by a push through
      // the centroid in the same direction, which either slows too or does not.
      //
      // How far it kept up with the finger over a whole push through its
      // centroid, relative to its carrier: a free object goes with the
      // finger. This sees a stop that the end speed misses when the carrier
      // moved too and its marks were hidden in a frame, so that the end speed
      // was the world's (random-23: 1 mm relative over 50 mm of finger).
      const auto at = CentroidOffsets(c.motions, shape.centroid);
      auto kept_up = [&](std::size_t i) {
        const PushObservation* p = u[i];
        if (!(p->finger_travel_m > 0.01) || i + 1 >= at.size()) return 1.0;
        return (at[i + 1] - at[i]).dot(p->direction) / p->finger_travel_m;
      };
      std::vector<const PushObservation*> stops;
      std::vector<const PushObservation*> went_on;        // through the centroid, not stopped
      std::vector<const PushObservation*> slowed_beside;  // see below
      const PushObservation* doubt = nullptr;
      const PushObservation* turned_away = nullptr;  // slowed, but as a free body turns
      // How far from where the scan saw it the pushes took it: a bounded body
      // stays within `bound_range_m`.
      double farthest = 0;
      for (const auto& d : at) farthest = std::max(farthest, (d - at.front()).norm());
      std::optional<std::string> took_carrier_reason, pressed_reason, along_bound_reason;
      std::optional<double> beyond_bounds;  // how far out along an axis a stop was
      const bool carrier_guessed = std::any_of(
          u.begin(), u.end(), [](const PushObservation* p) { return p->carrier_turn_assumed; });
      const bool placed_by_marks =
          !carrier_guessed && std::none_of(u.begin(), u.end(), [](const PushObservation* p) {
            return p->outline_tracked;
          });
      for (std::size_t i = 0; i < u.size(); ++i) {
        const PushObservation* p = u[i];
        // (A neighbour that stopped it held it back, not a bound of its own:
        // random-11, a free box pushed back into an axis neighbour it stood
        // flush against, fell behind the finger and was bounded at 0.85.)
        const double ratio = p->through_centroid && !p->stopped_by_neighbour
                                 ? std::min(p->end_speed_ratio, kept_up(i))
                                 : p->end_speed_ratio;
        // A free object that turns under the finger keeps some speed (see
        // ClassifyOptions::stall_ratio): a push with a moment that all but
        // stopped met a bound, and needs no push through the centroid to say so.
        // Nor can it turn fast about its own centroid (see
        // ClassifyOptions::held_turn_radius_ratio).
        // (Unless it then slid farther than any bound allows: the finger lost
        // it as it turned away; random-44 at 3x, a free child that stalled at
        // 3% of the finger's speed and then slid 45 mm back.)
        const bool lost_by_finger =
            !p->through_centroid && !p->blocked && farthest > o.bound_range_m && !carrier_guessed;
        const bool stalled =
            !lost_by_finger &&
            ((!p->through_centroid && !p->outline_tracked && p->end_speed_ratio < o.stall_ratio) ||
             TurnedWhileHeld(*p, shape, o) || WentAside(*p, o));
        // A doubt is settled by a push through the centroid along its line,
        // either way: the check goes back the other way (see below).
        const bool along_doubt = doubt && std::abs(p->direction.dot(doubt->direction)) > 0.7;
        // Slid on its carrier, then took the carrier along: a bound.
        const bool took_carrier =
            p->through_centroid && !p->blocked && p->finger_travel_m > 0.01 &&
            p->carrier_along_m >= o.took_carrier_share * p->finger_travel_m &&
            p->slid_on_carrier_m < o.took_carrier_child_share * p->finger_travel_m;
        if (took_carrier && !took_carrier_reason) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "pushed through its centroid, it slid %.0f%% of the finger's travel on its "
                        "carrier and then took the carrier %.1f mm along: held at a bound",
                        100 * std::max(0.0, p->slid_on_carrier_m / p->finger_travel_m),
                        1e3 * p->carrier_along_m);
          took_carrier_reason = buf;
        }
        // Pressed hard without the force limit: held, and the finger slid off.
        const bool pressed = PressedAgainstABound(*p, o);
        if (pressed && !pressed_reason) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "pushed through its centroid, the force rose to %.1f N, %.0f times the "
                        "%.2f N that slid it, short of the force limit: pressed against a bound",
                        p->peak_force_n, p->peak_force_n / p->median_force_n, p->median_force_n);
          pressed_reason = buf;
        }
        // Held on the finger's line, it went off it: along a bound.
        const bool slid_along_bound =
            p->through_centroid && !p->blocked && p->end_arm_m && shape.friction_radius_m > 0 &&
            *p->end_arm_m < o.centred_arm_ratio * shape.friction_radius_m && p->end_heading_rad &&
            *p->end_heading_rad > o.centred_heading_rad &&
            *p->end_heading_rad <= kFingerForceMaxRad && ratio < o.centred_aside_ratio;
        if (slid_along_bound && !along_bound_reason) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "pushed through its centroid, it stayed %.1f mm from the finger's line "
                        "but went off at %.0f degrees at %.0f%% of the finger's speed: it slid "
                        "along a bound",
                        *p->end_arm_m * 1e3, *p->end_heading_rad * 180 / M_PI, 100 * ratio);
          along_bound_reason = buf;
        }
        const bool would_stop = p->blocked || (p->through_centroid && ratio < o.doubtful_ratio) ||
                                stalled || took_carrier || pressed || slid_along_bound;
        // Stopped by its slowdown alone, in a push that ended beside its
        // centroid: as a free body turning under the finger slows too. (Not
        // on a carrier whose turn was guessed: its stop relative to it is a
        // guess too; random-1229, a rail child so pushed again, met its
        // rail's end at 13 N, was taken to have gone clear of its round
        // carrier, stood beside it and was called free at 1.00.)
        if (would_stop && !stalled && !took_carrier && !pressed && !slid_along_bound &&
            !p->carrier_turn_assumed && StoppedBesideCentroid(*p, shape, o))
          slowed_beside.push_back(p);
        // A stop farther along either axis from where the scan saw it than
        // any bound reaches (bounds are boxes on the axes) was something
        // else's: an unseen neighbour, a corner it jammed in. Only where
        // marks placed it: an outline's place, or a carrier's guessed turn,
        // is too coarse for it (random-120 under a finger with no grip: an
        // outline-followed bounded child seemed to stop 26.7 mm out).
        const double stop_at =
            i + 1 < at.size() ? (at[i + 1] - at.front()).cwiseAbs().maxCoeff() : 0.0;
        if (would_stop && placed_by_marks && stop_at > o.bound_range_m) {
          if (!beyond_bounds) beyond_bounds = stop_at;
          if (along_doubt) doubt = nullptr;  // checked: what stopped it there was no bound
        } else if (would_stop) {
          stops.push_back(p);
          if (along_doubt) doubt = nullptr;
        } else if (p->through_centroid) {  // (a blocked push is a stop)
          went_on.push_back(p);
          if (along_doubt) doubt = nullptr;  // it went on freely along the line where it had slowed
        } else if (!p->through_centroid && p->end_speed_ratio < o.doubtful_ratio) {
          if (TurnedAwayFreely(*p, shape, o))
            turned_away = p;
          else
            doubt = p;
        }
      }
      // A stop in a push that ended beside the centroid (it turned under the
      // finger) is one a free body makes too: where a later push through the
      // centroid the same way went on, nothing held it there (see the check
      // asked for below, under kBounded).
      auto slowed_only_beside = [&](const PushObservation* s) {
        return std::find(slowed_beside.begin(), slowed_beside.end(), s) != slowed_beside.end();
      };
      auto index_of = [&](const PushObservation* p) {
        return std::find(u.begin(), u.end(), p) - u.begin();
      };
      const auto dismissed = std::remove_if(stops.begin(), stops.end(), [&](const auto* s) {
        return slowed_only_beside(s) &&
               std::any_of(went_on.begin(), went_on.end(), [&](const PushObservation* p) {
                 return index_of(p) > index_of(s) && p->direction.dot(s->direction) > kSameWayCos;
               });
      });
      const bool stop_dismissed = dismissed != stops.end();
      stops.erase(dismissed, stops.end());
      const bool stopped = !stops.empty();
      if (!stopped && doubt) {
        // Back through the centroid, the other way: a bound stops it there
        // too, unless its range along the push is wider than the check's
        // travel, and a free body slides the whole way. The same way again
        // would stop at once on a bound, but a third push would then be
        // needed for the other limit.
        v.settled = false;
        v.next = NextPush::kBoundedSide;
        v.next_direction = -doubt->direction;
        v.check_offset = -at.front();
        k.reason = "slowed to " + std::to_string(static_cast<int>(100 * doubt->end_speed_ratio)) +
                   "% of the finger's speed: a bound or a turn; checking with a push back "
                   "through its centroid";
        return v;
      }
      if (!stopped) {
        // Bounds farther than it slid are not excluded. How far: from where
        // the scan saw it, where a bounded object's stops lie within
        // `bound_range_m` (a slide back past its start shows nothing beyond
        // its first push's side).
        const double slid = farthest;
        // Bayes over the two: P(slid this far | bounded) is the share of
        // stops beyond it, P(... | free) is 1.
        const double prior = shape.on_carrier ? o.bounded_prior_on_carrier : o.bounded_prior;
        const double beyond = prior * std::max(0.0, 1.0 - slid / o.bound_range_m);
        const double bounded = beyond / (beyond + 1.0 - prior);
        k.confidence *= 1.0 - bounded;
        // A slide this short leaves a bound likely: checked back through the
        // centroid (as a doubt is, above), once.
        if (bounded > o.check_slide_bounded && u.size() < 2) {
          v.settled = false;
          v.next = NextPush::kBoundedSide;
          v.next_direction = -u.back()->direction;
          v.stands_unchecked = true;
          v.check_offset = -at.front();
          char buf[160];
          std::snprintf(buf, sizeof buf,
                        "slid only %.1f mm without a stop, so bounded at %.0f%%: a push back "
                        "through its centroid checks it",
                        slid * 1e3, 100 * bounded);
          AddReason(&k, buf);
          return v;
        }
        if (stop_dismissed)
          AddReason(&k,
                    "it slowed as it turned under the finger in a push through its centroid, "
                    "but pushed that way again it went on: no bound held it");
        // Say why it is no surer (a bound beyond the slide is not excluded).
        constexpr double kWorthSaying = 0.01;
        if (bounded > kWorthSaying) {
          char buf[160];
          std::snprintf(buf, sizeof buf,
                        "it went at most %.1f mm from where the scan saw it without a stop: "
                        "bounded at %.0f%%, by a bound beyond that",
                        slid * 1e3, 100 * bounded);
          AddReason(&k, buf);
        }
        if (beyond_bounds) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "stopped %.1f mm along an axis from where the scan saw it, beyond any "
                        "bound (%.0f mm): held by something not in the model, and taken as free",
                        *beyond_bounds * 1e3, o.bound_range_m * 1e3);
          AddReason(&k, buf);
          k.confidence = std::min(k.confidence, o.beyond_bounds_confidence);
        }
        if (turned_away)
          AddReason(&k, "slowed to " +
                            std::to_string(static_cast<int>(100 * turned_away->end_speed_ratio)) +
                            "% of the finger's speed while turning away as a free body does: not "
                            "checked through its centroid");
        break;
      }
      // A stop that a turn about one point explains about as well: the
      // pivot held it, not a bound (random-698: an axis child whose outline
      // turned about its centroid, and a check back through it that did not
      // move it).
      // (Over two pushes or more: one push's turn is always a turn about
      // some point, and a bounded body's check slides it back, which no turn
      // about that point explains.)
      if (u.size() >= 2 && c.axis_over_free_bic < o.axis_over_bounded_bic) {
        k.type = ConstraintType::kAxis;
        k.center = c.axis_center;
        k.confidence = std::min(k.confidence, o.axis_over_bounded_confidence);
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "it stopped, but turned about (%.3f, %.3f), an axis fit %.0f short of the "
                      "free one in BIC: held on an axis rather than bounded",
                      c.axis_center.x(), c.axis_center.y(), c.axis_over_free_bic);
        k.reason = buf;
        break;
      }
      // Free motion that the force limit stopped: it met its bounds.
      k.type = ConstraintType::kBounded;
      Interval x{0, 0}, y{0, 0};
      for (const auto& d : at) {
        x = {std::min(x.lo, d.x()), std::max(x.hi, d.x())};
        y = {std::min(y.lo, d.y()), std::max(y.hi, d.y())};
      }
      k.limits_x = x;
      k.limits_y = y;
      // The extent is known once both sides were tried: a stop, and a push
      // the other way (a stop too, or a slide whose far end is that side's
      // limit as far as is known), or after three pushes; until then the
      // type is still bounded, and the explorer pushes back through the
      // centroid.
      bool opposite = false;
      for (const auto* s : stops)
        for (const auto* p : u) opposite = opposite || s->direction.dot(p->direction) < -0.5;
      k.reason = "bounded: limits are the offsets seen so far";
      if (took_carrier_reason) *k.reason += "; " + *took_carrier_reason;
      if (pressed_reason) *k.reason += "; " + *pressed_reason;
      if (along_bound_reason) *k.reason += "; " + *along_bound_reason;
      const auto aside = std::find_if(stops.begin(), stops.end(), [&](const PushObservation* p) {
        return WentAsideOnly(*p, o);
      });
      if (aside != stops.end())
        *k.reason += "; its centroid went off at " + Degrees(*(*aside)->end_heading_rad) +
                     " degrees to the push: held along it";
      if (std::all_of(
              stops.begin(), stops.end(),
              [&](const PushObservation* p) { return p->carrier_moved_m > o.dragged_carrier_m; }) &&
          k.confidence > o.dragged_stop_confidence) {
        k.confidence = o.dragged_stop_confidence;
        *k.reason +=
            "; stopped only relative to a carrier that moved with it: a free child drags its "
            "carrier too";
      }
      if (std::all_of(stops.begin(), stops.end(),
                      [](const PushObservation* p) { return p->stopped_touching_neighbour; }) &&
          k.confidence > o.touching_stop_confidence) {
        k.confidence = o.touching_stop_confidence;
        *k.reason +=
            "; it touched a neighbour at every stop: turning, it may have jammed against it";
      }
      CapStopsAFreeBodyCouldMake(stops, shape, o, &k);
      // Held that near on both sides of the push line (a box of bounds that
      // small is rare: each side's limit lies anywhere within
      // `bound_range_m`), it is held where it stands: on an axis where a push
      // turned it, else fixed. Over seeds 1-240 and 361-720 at 1x and 3x, 11
      // of the 12 bounded verdicts so near were wrong (7 axes, 3 fixed bodies
      // and a rail); with this, 7 verdicts: 2 arcs right (random-122, 484),
      // 3 of the right class, and random-230's 1.9 mm box lost.
      if (farthest < o.tiny_bounds_m && opposite) {
        const bool turned = std::isfinite(c.axis_over_free_bic);
        k.type = turned ? ConstraintType::kAxis : ConstraintType::kFixed;
        k.limits_x = k.limits_y = Interval{};
        if (turned) k.center = c.axis_center;
        k.confidence = std::min(k.confidence, o.tiny_bounds_confidence);
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "it moved at most %.1f mm from where the scan saw it, stopped both ways: "
                      "no bound is that near, so it is held where it stands%s",
                      farthest * 1e3, turned ? ", turning: an axis" : "");
        k.reason = buf;
        break;
      }
      // Hardly moved at all (so far, one way): a bound that near is rare, and a body jammed
      // against a neighbour, or an axis or fixed body that gave a little,
      // stops as soon (random-150: an axis box flush against a free one,
      // blocked at 1.8 mm with a moment and at 1.5 mm through its centroid,
      // was bounded at 0.95).
      if (farthest < o.tiny_bounds_m && k.confidence > o.tiny_bounds_confidence) {
        k.confidence = o.tiny_bounds_confidence;
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "; it moved at most %.1f mm from where the scan saw it: held that near, "
                      "it may be jammed, or give a little where it is fixed",
                      farthest * 1e3);
        *k.reason += buf;
      }
      if (!opposite && u.size() < 3) {
        v.settled = false;
        v.next = NextPush::kBoundedSide;
        v.next_direction = -stops.back()->direction;
        return v;
      }
      // Every stop one that a free body turning under the finger makes too:
      // through the centroid the same way again, a bound holds it where it
      // is and a free body slides on (see `stop_dismissed`). Over seeds 1-720
      // and 1081-1200 at 1x and 3x, 11 of the 29 bounded verdicts resting on
      // such stops alone were wrong (8 free bodies, 3 rails).
      if (u.size() < 3 && std::all_of(stops.begin(), stops.end(), slowed_only_beside)) {
        v.settled = false;
        v.next = NextPush::kBoundedSide;
        v.next_direction = stops.back()->direction;
        *k.reason +=
            "; checking with a push through its centroid the same way: a bound holds it there, "
            "a free body slides on";
        return v;
      }
      break;
    }
    default:
      break;
  }
  v.settled = true;
  v.next = NextPush::kNone;
  return v;
}

// A verdict that took a round carrier's unseen turn as none is a guess, one
// that rests on an outline's motion is coarse, and one that took an unseen
// carrier as still is no surer than its `fixed`; marks that no rigid motion
// explains may be two objects.
Verdict Settle(const Classified& c, const std::vector<const PushObservation*>& u,
               const ChildShape& shape, const ClassifyOptions& o) {
  Verdict v = SettleSeen(c, u, shape, o);
  model::Constraint& k = v.constraint;
  auto cap = [&](double limit, const char* why) {
    k.confidence = std::min(k.confidence, limit);
    AddReason(&k, why);
  };
  if (k.confidence > 0 && std::any_of(u.begin(), u.end(), [](const PushObservation* p) {
        return p->carrier_turn_assumed;
      }))
    cap(o.round_fixed_confidence,
        "its carrier's turn could not be seen (a round outline, or none, on a moving or turning "
        "carrier): taken as none");
  if (k.confidence > o.outline_confidence &&
      std::any_of(u.begin(), u.end(), [](const PushObservation* p) { return p->outline_tracked; }))
    cap(o.outline_confidence,
        "its motion, or its carrier's, was seen only in the outline in range images: coarser than "
        "marks");
  // (Said even where it is less sure already: it is what stopped it.)
  if (k.type == ConstraintType::kFree &&
      std::any_of(u.begin(), u.end(),
                  [](const PushObservation* p) { return p->stopped_by_neighbour; }))
    cap(o.neighbour_stop_confidence,
        "a neighbour stopped it: a bound of its own beyond there is not excluded");
  double still = 1.0;
  for (const auto* p : u)
    if (p->carrier_still_confidence) still = std::min(still, *p->carrier_still_confidence);
  if (k.confidence > still)
    cap(still,
        "its carrier's motion was not seen: taken as none, as its own pushes never moved it");
  if (k.confidence > o.non_rigid_confidence && c.misfit > o.max_rigid_misfit) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "its marks did not move as one rigid body (chi-square %.0f per degree of "
                  "freedom of the free fit): it may be two objects",
                  c.misfit);
    cap(o.non_rigid_confidence, buf);
  }
  return v;
}

}  // namespace

double BoundReach(const Eigen::Vector2d& offset, const Eigen::Vector2d& direction,
                  double bound_range_m) {
  double reach = kInf;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(direction[i]) < 1e-9) continue;
    const double room = bound_range_m - std::copysign(1.0, direction[i]) * offset[i];
    reach = std::min(reach, std::max(0.0, room) / std::abs(direction[i]));
  }
  return reach;
}

bool ClassifyOptions::IsValid(std::string* why) const {
  auto bad = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(sigma_m > 0 && std::isfinite(sigma_m))) return bad("sigma_m must be finite and > 0");
  if (!(scale_error >= 0 && scale_error < 0.5)) return bad("scale_error must be in [0, 0.5)");
  if (!(axis_center_sigma_m > 0)) return bad("axis_center_sigma_m must be > 0");
  if (!(min_direction_change_rad > 0 && min_direction_change_rad <= M_PI / 2))
    return bad("min_direction_change_rad must be in (0, pi/2]");
  if (!(paper_threshold_m > 0)) return bad("paper_threshold_m must be > 0");
  if (!(axis_pivot_drift_m > 0)) return bad("axis_pivot_drift_m must be > 0");
  if (!(axis_steady_pivot_m >= 0 && axis_steady_pivot_m <= axis_pivot_drift_m))
    return bad("axis_steady_pivot_m must be in [0, axis_pivot_drift_m]");
  if (!(axis_steady_turn_rad > 0)) return bad("axis_steady_turn_rad must be > 0");
  if (!(round_fixed_confidence >= 0 && round_fixed_confidence <= 1))
    return bad("round_fixed_confidence must be in [0, 1]");
  if (!(outline_confidence >= 0 && outline_confidence <= 1))
    return bad("outline_confidence must be in [0, 1]");
  if (min_marks < 2) return bad("min_marks must be >= 2");
  if (!(rail_direction_sigma_rad > 0)) return bad("rail_direction_sigma_rad must be > 0");
  if (!(bounded_prior >= 0 && bounded_prior < 1)) return bad("bounded_prior must be in [0, 1)");
  if (!(bounded_prior_on_carrier >= 0 && bounded_prior_on_carrier < 1))
    return bad("bounded_prior_on_carrier must be in [0, 1)");
  if (!(bound_range_m > 0)) return bad("bound_range_m must be > 0");
  if (!(beyond_bounds_confidence >= 0 && beyond_bounds_confidence <= 1))
    return bad("beyond_bounds_confidence must be in [0, 1]");
  if (!(tiny_bounds_m >= 0)) return bad("tiny_bounds_m must be >= 0");
  if (!(axis_over_bounded_bic >= 0)) return bad("axis_over_bounded_bic must be >= 0");
  if (!(axis_over_bounded_confidence >= 0 && axis_over_bounded_confidence <= 1))
    return bad("axis_over_bounded_confidence must be in [0, 1]");
  if (!(tiny_bounds_confidence >= 0 && tiny_bounds_confidence <= 1))
    return bad("tiny_bounds_confidence must be in [0, 1]");
  if (!(still_once_confidence >= 0 && still_once_confidence <= 1))
    return bad("still_once_confidence must be in [0, 1]");
  if (!(still_once_min_arm_m >= 0)) return bad("still_once_min_arm_m must be >= 0");
  if (!(neighbour_stop_confidence >= 0 && neighbour_stop_confidence <= 1))
    return bad("neighbour_stop_confidence must be in [0, 1]");
  if (!(check_slide_bounded >= 0 && check_slide_bounded <= 1))
    return bad("check_slide_bounded must be in [0, 1]");
  if (!(held_both_ways_confidence >= 0 && held_both_ways_confidence <= 1))
    return bad("held_both_ways_confidence must be in [0, 1]");
  if (!(doubtful_ratio > 0 && doubtful_ratio < 1)) return bad("doubtful_ratio must be in (0, 1)");
  if (!(stall_ratio >= 0 && stall_ratio <= doubtful_ratio))
    return bad("stall_ratio must be in [0, doubtful_ratio]");
  if (!(free_turn_radius_ratio >= 0 && std::isfinite(free_turn_radius_ratio)))
    return bad("free_turn_radius_ratio must be finite and >= 0");
  if (!(min_end_turn_per_m > 0 && std::isfinite(min_end_turn_per_m)))
    return bad("min_end_turn_per_m must be finite and > 0");
  if (!(round_follow_ratio >= 0 && round_follow_ratio <= 1))
    return bad("round_follow_ratio must be in [0, 1]");
  if (!(held_turn_radius_ratio >= 0 && held_turn_radius_ratio < 1))
    return bad("held_turn_radius_ratio must be in [0, 1)");
  if (!(free_heading_max_rad > 0 && free_heading_max_rad <= M_PI))
    return bad("free_heading_max_rad must be in (0, pi]");
  if (!(dragged_carrier_m >= 0)) return bad("dragged_carrier_m must be >= 0");
  if (!(held_force_ratio > 1 && std::isfinite(held_force_ratio)))
    return bad("held_force_ratio must be finite and > 1");
  if (!(held_force_min_n >= 0 && std::isfinite(held_force_min_n)))
    return bad("held_force_min_n must be finite and >= 0");
  if (!(took_carrier_share > 0 && took_carrier_share <= 1))
    return bad("took_carrier_share must be in (0, 1]");
  if (!(took_carrier_child_share >= 0 && took_carrier_child_share <= 1))
    return bad("took_carrier_child_share must be in [0, 1]");
  if (!(max_rigid_misfit > 1)) return bad("max_rigid_misfit must be > 1");
  if (!(non_rigid_confidence >= 0 && non_rigid_confidence <= 1))
    return bad("non_rigid_confidence must be in [0, 1]");
  if (!(dragged_stop_confidence >= 0 && dragged_stop_confidence <= 1))
    return bad("dragged_stop_confidence must be in [0, 1]");
  if (!(touching_stop_confidence >= 0 && touching_stop_confidence <= 1))
    return bad("touching_stop_confidence must be in [0, 1]");
  if (!(off_centre_arm_ratio > 0 && std::isfinite(off_centre_arm_ratio)))
    return bad("off_centre_arm_ratio must be finite and > 0");
  if (!(off_centre_stop_confidence >= 0 && off_centre_stop_confidence <= 1))
    return bad("off_centre_stop_confidence must be in [0, 1]");
  if (!(off_line_heading_rad > 0 && off_line_heading_rad <= M_PI / 2))
    return bad("off_line_heading_rad must be in (0, pi/2]");
  if (!(centred_arm_ratio >= 0 && centred_arm_ratio <= off_centre_arm_ratio))
    return bad("centred_arm_ratio must be in [0, off_centre_arm_ratio]");
  if (!(centred_heading_rad > 0 && centred_heading_rad <= M_PI / 2))
    return bad("centred_heading_rad must be in (0, pi/2]");
  if (!(centred_aside_ratio >= 0 && centred_aside_ratio <= 1))
    return bad("centred_aside_ratio must be in [0, 1]");
  if (!(aside_stop_confidence >= 0 && aside_stop_confidence <= 1))
    return bad("aside_stop_confidence must be in [0, 1]");
  return true;
}

Verdict ClassifyByModelSelection(const std::vector<PushObservation>& pushes,
                                 const ChildShape& shape, const ClassifyOptions& o) {
  Verdict none;
  none.bic = {kInf, kInf, kInf, kInf};
  std::string why;
  if (!o.IsValid(&why)) {
    none.constraint.reason = "classifier options: " + why;
    return none;
  }
  const auto u = UsablePushes(pushes, o.min_marks);
  if (u.empty()) {
    none.constraint.reason = pushes.empty()
                                 ? "not pushed yet"
                                 : "no push saw at least " + std::to_string(o.min_marks) +
                                       " of its marks before and after";
    return none;
  }
  const Fits f = FitAll(u, shape, o);
  std::array<double, 4> bic{};
  int best = 0;
  for (int m = 0; m < 4; ++m) {
    bic[m] = f.chi2[m] + f.k[m] * std::log(std::max(1, f.n));
    if (bic[m] < bic[best]) best = m;
  }
  double z = 0;
  for (int m = 0; m < 4; ++m) z += std::exp(-0.5 * (bic[m] - bic[best]));
  Classified c;
  c.confidence = 1.0 / z;
  const ConstraintType types[4] = {ConstraintType::kFixed, ConstraintType::kRail,
                                   ConstraintType::kAxis, ConstraintType::kFree};
  c.type = types[best];
  c.rail_dir = {std::cos(f.rail_phi), std::sin(f.rail_phi)};
  c.axis_center = f.axis_c;
  // The motions each push made under the chosen model (for limits).
  for (std::size_t k = 0; k < u.size(); ++k) {
    model::Motion2 m;
    if (best == kRailM) {
      m.t = f.rail_s[k] * c.rail_dir;
    } else if (best == kAxisM) {
      m.theta = f.axis_theta[k];
      m.t = f.axis_c - Eigen::Rotation2Dd(m.theta) * f.axis_c;
    } else if (best == kFreeM) {
      m = f.free_motion[k];
    }
    c.motions.push_back(m);
  }
  c.misfit = f.chi2[kFreeM] / std::max(1, f.n - f.k[kFreeM]);
  c.axis_over_free_bic = bic[kAxisM] - bic[kFreeM];
  Verdict v = Settle(c, u, shape, o);
  v.bic = bic;
  return v;
}

Verdict ClassifyPaper(const std::vector<PushObservation>& pushes, const ChildShape& shape,
                      const ClassifyOptions& options) {
  ClassifyOptions o = options;
  o.still_once_confidence = 0;  // the paper's rule: stillness needs two directions
  Verdict none;
  none.bic = {kInf, kInf, kInf, kInf};
  std::string why;
  if (!o.IsValid(&why)) {
    none.constraint.reason = "classifier options: " + why;
    return none;
  }
  const auto u = UsablePushes(pushes, std::max(3, o.min_marks));  // formula (1) needs three
  if (u.empty()) {
    none.constraint.reason =
        pushes.empty() ? "not pushed yet" : "no push saw three of its marks before and after";
    return none;
  }
  Classified c;
  bool any_free = false, any_axis = false, any_rail = false;
  for (const auto* p : u) {
    auto fit = motion::FitFormula1(p->before, p->after);
    const model::Motion2 m = fit.ok() ? fit.value->motion : model::Motion2{};
    c.motions.push_back(m);
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const auto& q : p->before) centre += q;
    centre /= static_cast<double>(p->before.size());
    double radius = 0;
    for (const auto& q : p->before) radius = std::max(radius, (q - centre).norm());
    const double moved = (motion::Apply(m, centre) - centre).norm();
    const double turned = std::abs(m.theta) * radius;
    const bool t = moved > o.paper_threshold_m, r = turned > o.paper_threshold_m;
    if (t && r) {
      any_free = true;
    } else if (r) {
      any_axis = true;
      if (auto pin = motion::FixedPoint(m)) c.axis_center = *pin;
    } else if (t) {
      any_rail = true;
      const Eigen::Vector2d d = motion::Apply(m, centre) - centre;
      c.rail_dir = d.normalized();
    }
  }
  c.type = any_free   ? ConstraintType::kFree
           : any_axis ? ConstraintType::kAxis
           : any_rail ? ConstraintType::kRail
                      : ConstraintType::kFixed;
  c.confidence = 0.9;  // the paper gives none: a fixed stand-in
  return Settle(c, u, shape, o);
}

}  // namespace hv::learn
