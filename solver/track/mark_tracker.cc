#include "solver/track/mark_tracker.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <tuple>

#include <Eigen/Geometry>

namespace hv::track {
namespace {

double MeanTopHeight(const std::vector<Body>& bodies) {
  double s = 0;
  for (const auto& b : bodies) s += b.top_height_m;
  return bodies.empty() ? 0.0 : s / bodies.size();
}

// Matches each frame detection to at most one (body, mark) slot whose
// predicted position lies within `gate`, closest pairs first.
std::vector<bool> Match(const CameraFrame& frame, const std::vector<observe::DetectedMark>& found,
                        const std::vector<Body>& bodies,
                        const std::vector<motion::Points2>& predicted, double gate,
                        std::vector<std::vector<std::optional<Eigen::Vector2d>>>* out) {
  std::vector<std::tuple<double, std::size_t, std::size_t, std::size_t>>
      cand;  // d, body, mark, det
  std::vector<Eigen::Vector2d> world(found.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    for (std::size_t d = 0; d < found.size(); ++d) {
      world[d] = observe::PixelOnPlane(frame, found[d].pixel, bodies[b].top_height_m).head<2>();
      for (std::size_t i = 0; i < predicted[b].size(); ++i) {
        const double dist = (world[d] - predicted[b][i]).norm();
        if (dist <= gate) cand.emplace_back(dist, b, i, d);
      }
    }
  }
  std::sort(cand.begin(), cand.end());
  std::vector<bool> det_used(found.size(), false);
  out->assign(bodies.size(), {});
  for (std::size_t b = 0; b < bodies.size(); ++b)
    (*out)[b].assign(predicted[b].size(), std::nullopt);
  for (const auto& [dist, b, i, d] : cand) {
    if (det_used[d] || (*out)[b][i]) continue;
    det_used[d] = true;
    (*out)[b][i] =
        observe::PixelOnPlane(frame, found[d].pixel, bodies[b].top_height_m).head<2>().eval();
  }
  return det_used;
}

// A body whose marks all fell outside the gate (a jump when the finger
// starts or frees it, a fast spin, frames lost under the finger): every pair
// of its predicted marks and every pair of free detections as far apart as
// they are proposes a rigid motion; the one most detections agree with wins,
// and among equals the one turning least from the prediction (a square's
// marks repeat every quarter turn).
void Reacquire(const CameraFrame& frame, const std::vector<observe::DetectedMark>& found,
               const Body& body, const motion::Points2& predicted, double gate, double search,
               std::vector<bool>* used, std::vector<std::optional<Eigen::Vector2d>>* out) {
  if (predicted.size() < 2) return;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : predicted) centre += p;
  centre /= static_cast<double>(predicted.size());
  double spread = 0;
  for (const auto& p : predicted) spread = std::max(spread, (p - centre).norm());
  std::vector<std::size_t> near;
  std::vector<Eigen::Vector2d> world(found.size());
  for (std::size_t d = 0; d < found.size(); ++d) {
    world[d] = observe::PixelOnPlane(frame, found[d].pixel, body.top_height_m).head<2>();
    if (!(*used)[d] && (world[d] - centre).norm() <= spread + search) near.push_back(d);
  }
  std::size_t best_count = 0;
  double best_turn = 0;
  std::vector<int> best_assign;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    for (std::size_t j = 0; j < predicted.size(); ++j) {
      if (i == j) continue;
      const double dp = (predicted[j] - predicted[i]).norm();
      for (std::size_t d : near) {
        for (std::size_t e : near) {
          if (d == e || std::abs((world[e] - world[d]).norm() - dp) > gate) continue;
          auto f = motion::FitClosedForm({predicted[i], predicted[j]}, {world[d], world[e]});
          if (!f.ok()) continue;
          const model::Motion2& mo = f.value->motion;
          if ((motion::Apply(mo, centre) - centre).norm() > search) continue;
          std::vector<int> assign(predicted.size(), -1);
          std::vector<bool> taken(found.size(), false);
          std::size_t count = 0;
          for (std::size_t k = 0; k < predicted.size(); ++k) {
            double best = gate;
            const Eigen::Vector2d q = motion::Apply(mo, predicted[k]);
            for (std::size_t c : near) {
              if (taken[c]) continue;
              const double dist = (world[c] - q).norm();
              if (dist < best) best = dist, assign[k] = static_cast<int>(c);
            }
            if (assign[k] >= 0) taken[assign[k]] = true, ++count;
          }
          const double turn = std::abs(mo.theta);
          if (count > best_count || (count == best_count && count > 0 && turn < best_turn)) {
            best_count = count;
            best_turn = turn;
            best_assign = assign;
          }
        }
      }
    }
  }
  const std::size_t needed = std::min<std::size_t>(3, predicted.size());
  if (best_count < std::max<std::size_t>(2, needed)) return;
  for (std::size_t k = 0; k < predicted.size(); ++k) {
    if (best_assign[k] < 0) continue;
    (*used)[best_assign[k]] = true;
    (*out)[k] = world[best_assign[k]];
  }
}

// Pixel rectangles `reach` metres around every predicted mark. A mark is
// matched only within the gate of its prediction, so a reach of one gate
// finds every mark that can match (DetectMarksIn adds the surroundings).
std::vector<observe::PixelRect> RegionsAround(const CameraFrame& frame,
                                              const std::vector<Body>& bodies,
                                              const std::vector<motion::Points2>& predicted,
                                              double reach) {
  std::vector<observe::PixelRect> regions;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    for (const auto& p : predicted[b]) {
      const double z = bodies[b].top_height_m;
      const Eigen::Vector2d lo = frame.Project({p.x() - reach, p.y() - reach, z});
      const Eigen::Vector2d hi = frame.Project({p.x() + reach, p.y() + reach, z});
      regions.push_back({static_cast<int>(std::floor(std::min(lo.x(), hi.x()))),
                         static_cast<int>(std::floor(std::min(lo.y(), hi.y()))),
                         static_cast<int>(std::ceil(std::max(lo.x(), hi.x()))),
                         static_cast<int>(std::ceil(std::max(lo.y(), hi.y())))});
    }
  }
  return regions;
}

// The marks `frame` shows on `body`'s top within `reach` of `near`, in world
// x, y, less those at another body's pixels (`taken_px`).
std::vector<Eigen::Vector2d> FreeDetections(const CameraFrame& frame, const Body& body,
                                            const Eigen::Vector2d& near, double reach,
                                            const std::vector<Eigen::Vector2d>& taken_px,
                                            const TrackOptions& o) {
  const double depth = frame.world_T_camera.translation().z() - body.top_height_m;
  const Body around{body.id, body.top_height_m, {near}};
  const auto found = observe::DetectMarksIn(
      frame, depth, RegionsAround(frame, {around}, {{near}}, reach), o.marks);
  std::vector<Eigen::Vector2d> world;
  for (const auto& d : found) {
    bool taken = false;
    for (const auto& px : taken_px) taken = taken || (d.pixel - px).norm() < 1.5;
    if (!taken) world.push_back(observe::PixelOnPlane(frame, d.pixel, body.top_height_m).head<2>());
  }
  return world;
}

// The index of the detection nearest `q` within `tolerance` not yet `used`
// (then marked used); none if there is none.
std::optional<std::size_t> TakeNearest(const std::vector<Eigen::Vector2d>& world,
                                       const Eigen::Vector2d& q, double tolerance,
                                       std::vector<bool>* used) {
  std::optional<std::size_t> at;
  double nearest = tolerance;
  for (std::size_t c = 0; c < world.size(); ++c)
    if (!(*used)[c] && (world[c] - q).norm() <= nearest) nearest = (world[c] - q).norm(), at = c;
  if (at) (*used)[*at] = true;
  return at;
}

// Which of `found` lie at (within 1.5 px of) a mark `seen` gives a body,
// but those of body `except`.
std::vector<bool> AtSeenMarks(const CameraFrame& frame,
                              const std::vector<observe::DetectedMark>& found,
                              const std::vector<Body>& bodies,
                              const std::vector<std::vector<std::optional<Eigen::Vector2d>>>& seen,
                              std::optional<std::size_t> except) {
  std::vector<bool> at(found.size(), false);
  for (std::size_t c = 0; c < bodies.size(); ++c)
    for (const auto& p : seen[c]) {
      if (!p || c == except) continue;
      const Eigen::Vector2d px = frame.Project({p->x(), p->y(), bodies[c].top_height_m});
      for (std::size_t k = 0; k < found.size(); ++k)
        at[k] = at[k] || (found[k].pixel - px).norm() < 1.5;
    }
  return at;
}

// The frame after the push searched for `where`'s marks (as they last
// stood) as far as a body can have gone since, `search_m` plus
// `last_frame_search_m` around them, on detections no body but `except`
// has in `seen`; what is found goes to `out`, one per mark of `where`.
void SearchAfterPush(const CameraFrame& frame, double depth, const Body& where,
                     const std::vector<Body>& bodies,
                     const std::vector<std::vector<std::optional<Eigen::Vector2d>>>& seen,
                     std::optional<std::size_t> except, const TrackOptions& o,
                     std::vector<std::optional<Eigen::Vector2d>>* out) {
  const double reach = o.search_m + o.last_frame_search_m;
  const auto far = observe::DetectMarksIn(
      frame, depth, RegionsAround(frame, {where}, {where.marks}, reach + o.gate_m), o.marks);
  std::vector<bool> taken = AtSeenMarks(frame, far, bodies, seen, except);
  Reacquire(frame, far, where, where.marks, o.gate_m, reach, &taken, out);
}

}  // namespace

void BodyTrack::Pairs(motion::Points2* before, motion::Points2* after) const {
  before->clear();
  after->clear();
  for (std::size_t i = 0; i < first.size() && i < last.size(); ++i) {
    if (first[i] && last[i]) {
      before->push_back(*first[i]);
      after->push_back(*last[i]);
    }
  }
}

bool TrackOptions::IsValid(std::string* why) const {
  if (!marks.IsValid(why)) return false;
  if (!(first_gate_m > 0) || !(gate_m > 0)) {
    if (why) *why = "gates must be > 0";
    return false;
  }
  return true;
}

TrackResult TrackMarks(const std::vector<CameraFrame>& frames, const std::vector<Body>& bodies,
                       const TrackOptions& o) {
  TrackResult r;
  r.frames = static_cast<int>(frames.size());
  r.bodies.resize(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) r.bodies[b].id = bodies[b].id;
  if (frames.empty()) return r;
  const double depth = frames[0].world_T_camera.translation().z() - MeanTopHeight(bodies);

  // First frame: the marks as known, refreshed by what this frame sees.
  std::vector<motion::Points2> known(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) known[b] = bodies[b].marks;
  std::vector<std::vector<std::optional<Eigen::Vector2d>>> seen;
  Match(frames[0],
        observe::DetectMarksIn(frames[0], depth,
                               RegionsAround(frames[0], bodies, known, o.first_gate_m), o.marks),
        bodies, known, o.first_gate_m, &seen);
  std::vector<model::Motion2> current(bodies.size()), previous(bodies.size());
  std::vector<model::Motion2> last_fitted(bodies.size());  // the last frame its marks gave
  // Each mark on its own too: where it was last seen and how it moved then.
  // What the volume saw as one object may be two, moving apart.
  std::vector<std::vector<std::optional<Eigen::Vector2d>>> mark_at(bodies.size());
  std::vector<std::vector<Eigen::Vector2d>> mark_step(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    r.bodies[b].first = seen[b];
    r.bodies[b].last = seen[b];
    r.bodies[b].path.push_back(model::Motion2{});
    r.bodies[b].coasted.push_back(false);
    mark_at[b] = seen[b];
    mark_step[b].assign(seen[b].size(), Eigen::Vector2d::Zero());
  }

  for (std::size_t f = 1; f < frames.size(); ++f) {
    // Predict: the motion from the last frame repeated (constant velocity).
    std::vector<model::Motion2> predicted_motion(bodies.size());
    std::vector<motion::Points2> predicted(bodies.size());
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      const model::Motion2 step = motion::Compose(current[b], motion::Inverse(previous[b]));
      predicted_motion[b] = f >= 2 ? motion::Compose(step, current[b]) : current[b];
      for (std::size_t i = 0; i < bodies[b].marks.size(); ++i) {
        const Eigen::Vector2d base = r.bodies[b].first[i].value_or(bodies[b].marks[i]);
        predicted[b].push_back(motion::Apply(predicted_motion[b], base));
      }
    }
    // Look only where the marks can be: close around each body's predicted
    // marks, and farther around a body that lost them.
    std::vector<motion::Points2> own(bodies.size());  // each mark's own prediction
    for (std::size_t b = 0; b < bodies.size(); ++b)
      for (std::size_t i = 0; i < mark_at[b].size(); ++i)
        own[b].push_back(mark_at[b][i] ? Eigen::Vector2d(*mark_at[b][i] + mark_step[b][i])
                                       : predicted[b][i]);
    auto near = RegionsAround(frames[f], bodies, predicted, o.gate_m);
    for (const auto& r2 : RegionsAround(frames[f], bodies, own, o.gate_m)) near.push_back(r2);
    const auto found = observe::DetectMarksIn(frames[f], depth, near, o.marks);
    std::vector<bool> used = Match(frames[f], found, bodies, predicted, o.gate_m, &seen);
    // Marks the body's motion lost: by their own prediction.
    {
      std::vector<std::vector<std::optional<Eigen::Vector2d>>> alone;
      Match(frames[f], found, bodies, own, o.gate_m, &alone);
      for (std::size_t b = 0; b < bodies.size(); ++b)
        for (std::size_t i = 0; i < seen[b].size(); ++i)
          if (!seen[b][i] && alone[b][i]) {
            bool taken = false;
            for (std::size_t c = 0; c < bodies.size() && !taken; ++c)
              for (const auto& p : seen[c])
                taken = taken || (p && (*p - *alone[b][i]).norm() < 1e-9);
            if (!taken) seen[b][i] = alone[b][i];
          }
    }
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      int matched = 0;
      for (const auto& p : seen[b]) matched += p.has_value();
      if (matched >= 2 || predicted[b].size() < 2) continue;
      const auto wide =
          RegionsAround(frames[f], {bodies[b]}, {predicted[b]}, o.search_m + o.gate_m);
      const auto more = observe::DetectMarksIn(frames[f], depth, wide, o.marks);
      // What another body already took stays taken.
      std::vector<bool> taken(more.size(), false);
      for (std::size_t k = 0; k < more.size(); ++k)
        for (std::size_t d = 0; d < found.size(); ++d)
          taken[k] = taken[k] || (used[d] && (found[d].pixel - more[k].pixel).norm() < 1.0);
      Reacquire(frames[f], more, bodies[b], predicted[b], o.gate_m, o.search_m, &taken, &seen[b]);
      // Still lost in the frame after the push, where nothing moves and the
      // finger is gone: searched again from where its marks last put it, as
      // far as it can have gone since (a coasted prediction may have run off:
      // random-117's child, lost for 12 frames against its bound; or it spun
      // off the gates in that frame alone: random-112's child, followed to
      // the last frame and then seen by one mark).
      matched = 0;
      for (const auto& p : seen[b]) matched += p.has_value();
      if (matched >= 2 || f + 1 != frames.size() || !(o.last_frame_search_m > 0)) continue;
      motion::Points2 from_last;
      for (std::size_t i = 0; i < bodies[b].marks.size(); ++i)
        from_last.push_back(
            motion::Apply(last_fitted[b], r.bodies[b].first[i].value_or(bodies[b].marks[i])));
      // What another body's marks are stays theirs.
      SearchAfterPush(frames[f], depth, {bodies[b].id, bodies[b].top_height_m, from_last}, bodies,
                      seen, b, o, &seen[b]);
    }
    // In the frame after the push, a group of a body's marks that its
    // motion and their own lost while the rest stayed found may be another
    // object the volume took for part of it, turned or shoved away
    // (random-137: an axis disc beside a free one, one node; as the disc
    // turned, its four marks left their gates, one of them 10 mm off in two
    // frames, and none was seen in the last): searched for as a
    // rigid pattern of their own from where each was last seen, so that the
    // second motion shows and the node splits.
    if (f + 1 == frames.size() && o.last_frame_search_m > 0) {
      for (std::size_t b = 0; b < bodies.size(); ++b) {
        std::vector<std::size_t> lost;
        int matched = 0;
        for (std::size_t i = 0; i < seen[b].size(); ++i) {
          matched += seen[b][i].has_value();
          if (!seen[b][i] && r.bodies[b].first[i] && mark_at[b][i]) lost.push_back(i);
        }
        if (matched < 2 || lost.size() < 2) continue;
        Body group{bodies[b].id, bodies[b].top_height_m, {}};
        for (std::size_t i : lost) group.marks.push_back(*mark_at[b][i]);
        std::vector<std::optional<Eigen::Vector2d>> found_again(lost.size());
        SearchAfterPush(frames[f], depth, group, bodies, seen, std::nullopt, o, &found_again);
        for (std::size_t k = 0; k < lost.size(); ++k)
          if (found_again[k]) seen[b][lost[k]] = found_again[k];
      }
    }
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      BodyTrack& t = r.bodies[b];
      motion::Points2 from, to;
      for (std::size_t i = 0; i < seen[b].size(); ++i) {
        if (seen[b][i] && t.first[i]) {
          from.push_back(*t.first[i]);
          to.push_back(*seen[b][i]);
        }
      }
      previous[b] = current[b];
      auto fit = motion::FitClosedForm(from, to);

      if (fit.ok()) {
        current[b] = fit.value->motion;
        current[b].rms_residual_m.reset();
        last_fitted[b] = current[b];
      } else {
        current[b] = predicted_motion[b];
        ++t.frames_coasted;
      }
      t.path.push_back(current[b]);
      t.coasted.push_back(!fit.ok());
      t.last = seen[b];
      for (std::size_t i = 0; i < seen[b].size(); ++i) {
        if (!seen[b][i]) continue;
        mark_step[b][i] =
            mark_at[b][i] ? Eigen::Vector2d(*seen[b][i] - *mark_at[b][i]) : Eigen::Vector2d::Zero();
        mark_at[b][i] = seen[b][i];
      }
    }
  }
  return r;
}

std::optional<KnownCentreTurn> TurnAboutKnownCentre(const CameraFrame& frame, const Body& body,
                                                    const Eigen::Vector2d& centre_before,
                                                    const Eigen::Vector2d& centre_after,
                                                    const std::vector<Eigen::Vector2d>& taken_px,
                                                    double tolerance_m, double max_turn_rad,
                                                    const TrackOptions& o) {
  // A mark this near the centre hardly moves as the body turns.
  constexpr double kMinRadiusM = 0.004;
  std::vector<Eigen::Vector2d> arm;  // each mark from the centre, before
  double reach = 0;
  for (const auto& m : body.marks) {
    arm.push_back(m - centre_before);
    reach = std::max(reach, arm.back().norm());
  }
  if (arm.empty()) return std::nullopt;
  // The detections not another body's, from the new centre.
  std::vector<Eigen::Vector2d> world =
      FreeDetections(frame, body, centre_after, reach + tolerance_m, taken_px, o);
  for (auto& w : world) w -= centre_after;
  auto wrap = [](double a) { return std::remainder(a, 2 * M_PI); };
  std::optional<KnownCentreTurn> best;
  std::vector<double> tried;
  for (std::size_t k = 0; k < arm.size(); ++k) {
    const double r = arm[k].norm();
    if (r < kMinRadiusM) continue;
    for (const auto& w : world) {
      if (std::abs(w.norm() - r) > tolerance_m) continue;
      const double guess = wrap(std::atan2(w.y(), w.x()) - std::atan2(arm[k].y(), arm[k].x()));
      if (std::abs(guess) > max_turn_rad) continue;
      // Every mark to its nearest free detection at this turn, then the turn
      // that fits those pairs best (about the known centre).
      const Eigen::Rotation2Dd turn(guess);
      std::vector<bool> used(world.size(), false);
      double cross = 0, dot = 0;
      std::vector<std::pair<std::size_t, std::size_t>> pairs;
      for (std::size_t j = 0; j < arm.size(); ++j) {
        if (arm[j].norm() < kMinRadiusM) continue;
        const auto at = TakeNearest(world, turn * arm[j], tolerance_m, &used);
        if (!at) continue;
        pairs.emplace_back(j, *at);
        cross += arm[j].x() * world[*at].y() - arm[j].y() * world[*at].x();
        dot += arm[j].dot(world[*at]);
      }
      const double theta = std::atan2(cross, dot);
      KnownCentreTurn t;
      t.theta = theta;
      t.marks = static_cast<int>(pairs.size());
      for (const auto& [j, c] : pairs) {
        t.before.push_back(body.marks[j]);
        t.after.push_back(world[c] + centre_after);
      }
      // The same turn found again from another mark is not a rival.
      bool again = false;
      for (double a : tried) again = again || std::abs(wrap(a - theta)) < tolerance_m / r;
      tried.push_back(theta);
      if (again) continue;
      if (!best || t.marks > best->marks ||
          (t.marks == best->marks && std::abs(t.theta) < std::abs(best->theta)))
        best = t;
    }
  }
  return best;
}

std::optional<PatternFit> FindPattern(const CameraFrame& frame, const Body& body,
                                      const Eigen::Vector2d& near, double reach_m,
                                      const std::vector<Eigen::Vector2d>& taken_px,
                                      double tolerance_m, int min_marks, const TrackOptions& o) {
  // Two marks closer than this give too short a lever for the turn.
  constexpr double kMinPairM = 0.005;
  // Another motion fits as well as the best when its marks miss by no more
  // than this many times as much, or this little.
  constexpr double kRivalRatio = 3.0;
  constexpr double kRivalFloorM = 0.0001;
  const std::size_t n = body.marks.size();
  if (n < 2 || min_marks < 2) return std::nullopt;
  const std::vector<Eigen::Vector2d> world =
      FreeDetections(frame, body, near, reach_m, taken_px, o);
  // Every mark to its nearest free detection under `m`.
  auto place = [&](const model::Motion2& m) {
    PatternFit fit;
    std::vector<bool> used(world.size(), false);
    for (std::size_t k = 0; k < n; ++k) {
      const auto at = TakeNearest(world, motion::Apply(m, body.marks[k]), tolerance_m, &used);
      if (!at) continue;
      fit.before.push_back(body.marks[k]);
      fit.after.push_back(world[*at]);
    }
    fit.marks = static_cast<int>(fit.before.size());
    return fit;
  };
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& m : body.marks) centre += m / static_cast<double>(n);
  double spread = 0;
  for (const auto& m : body.marks) spread = std::max(spread, (m - centre).norm());
  std::vector<PatternFit> fits;  // each motion once
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double span = (body.marks[j] - body.marks[i]).norm();
      if (span < kMinPairM) continue;
      for (std::size_t a = 0; a < world.size(); ++a) {
        for (std::size_t b = 0; b < world.size(); ++b) {
          if (a == b || std::abs((world[b] - world[a]).norm() - span) > 2 * tolerance_m) continue;
          auto two = motion::FitClosedForm({body.marks[i], body.marks[j]}, {world[a], world[b]});
          if (!two.ok()) continue;
          PatternFit fit = place(two.value->motion);
          if (fit.marks < 2) continue;
          auto all = motion::FitClosedForm(fit.before, fit.after);
          if (!all.ok()) continue;
          fit.motion = all.value->motion;
          double sq = 0;
          for (std::size_t k = 0; k < fit.before.size(); ++k)
            sq += (motion::Apply(fit.motion, fit.before[k]) - fit.after[k]).squaredNorm();
          fit.rms_m = std::sqrt(sq / fit.before.size());
          // The same motion from another pair is kept once, as its best fit.
          const auto again = std::find_if(fits.begin(), fits.end(), [&](const PatternFit& g) {
            const double turn =
                std::abs(std::remainder(fit.motion.theta - g.motion.theta, 2 * M_PI));
            const double shift =
                (motion::Apply(fit.motion, centre) - motion::Apply(g.motion, centre)).norm();
            return turn * spread <= tolerance_m && shift <= tolerance_m;
          });
          if (again == fits.end())
            fits.push_back(fit);
          else if (fit.marks > again->marks ||
                   (fit.marks == again->marks && fit.rms_m < again->rms_m))
            *again = fit;
        }
      }
    }
  }
  // Most marks, then the closest fit. Another with as many marks that fits
  // nearly as closely leaves it in doubt (the true motion fits its marks
  // within their noise, a chance one seldom does).
  std::sort(fits.begin(), fits.end(), [](const PatternFit& x, const PatternFit& y) {
    return x.marks != y.marks ? x.marks > y.marks : x.rms_m < y.rms_m;
  });
  if (fits.empty() || fits[0].marks < min_marks) return std::nullopt;
  if (fits.size() > 1 && fits[1].marks == fits[0].marks &&
      fits[1].rms_m <= std::max(kRivalRatio * fits[0].rms_m, kRivalFloorM))
    return std::nullopt;
  return fits[0];
}

std::optional<double> MarkNoiseFromStillFrames(const CameraFrame& a, const CameraFrame& b,
                                               const std::vector<Body>& bodies,
                                               const TrackOptions& o) {
  const TrackResult r = TrackMarks({a, b}, bodies, o);
  std::vector<double> moved;  // each mark's displacement between the frames
  for (const auto& t : r.bodies) {
    motion::Points2 p, q;
    t.Pairs(&p, &q);
    for (std::size_t i = 0; i < p.size(); ++i) moved.push_back((q[i] - p[i]).norm());
  }
  if (moved.size() < 3) return std::nullopt;
  // A displacement is the difference of two noisy positions: per component
  // variance 2 sigma^2, so its length is Rayleigh with scale sqrt(2) sigma,
  // whose median is sqrt(2 ln 2) times that. The median gives a first sigma
  // that a few wrong pairs cannot move (random-20: one mark matched to a
  // neighbour's 1 to 2.5 mm off made the mean 20 times the noise); the mean
  // square over the pairs within 4 Rayleigh scales (all but 3e-4 of true
  // ones) then gives the efficient estimate.
  std::vector<double> sorted = moved;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double first = sorted[sorted.size() / 2] / (std::sqrt(2 * std::log(2.0)) * std::sqrt(2.0));
  const double keep = 4 * std::sqrt(2.0) * first;
  double sum = 0;
  int n = 0;
  for (double d : moved) {
    if (d > keep) continue;
    sum += d * d;
    ++n;
  }
  if (n < 3) return std::nullopt;
  return std::sqrt(sum / n / 4.0);  // each of 2 components differs by 2 sigma^2
}

}  // namespace hv::track
