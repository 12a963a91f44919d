// Mark detection and tracking on frames from the emulated camera: marks are
// found to a fraction of a pixel, searching only predicted regions finds what
// the whole frame finds, and a pushed block is followed through frames where
// the finger hides one of its marks and where a mark is gone for good.
#include "solver/track/mark_tracker.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "devices/camera/camera.h"
#include "solver/learn/model_update.h"
#include "solver/motion/rigid_fit.h"
#include "tests/support/random_scene.h"

namespace hv::track {
namespace {

constexpr double kNoisyCentroidTolPx = 0.3;  // 2 DN noise, 0.7 px blur on a ~8 px mark
constexpr double kMarkTolM = 0.3e-3;         // the same on the top, about 0.6 mm per px
constexpr double kGateM = 0.004;             // TrackOptions' default gate

scene::Scene Blocks(std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  scene::Scene s;
  s.name = "blocks";
  for (int i = 0; i < count; ++i) {
    scene::SceneObject o;
    o.id = "block" + std::to_string(i);
    o.shape = scene::Shape::Box(0.05 + 0.01 * u(rng), 0.04 + 0.01 * u(rng), 0.03 + 0.01 * u(rng));
    // A row along x, 80 mm apart, each shifted and turned at random.
    o.pose = {-0.12 + 0.08 * i + 0.005 * u(rng), 0.1 * u(rng), M_PI * u(rng)};
    o.mass = 0.2;
    s.objects.push_back(o);
  }
  s.seed = static_cast<std::int64_t>(seed);
  return s;
}

Eigen::Vector3d MarkInWorld(const world::Solid& s, std::size_t k) {
  return s.world_T_body * Eigen::Vector3d(s.top_marks[k].x(), s.top_marks[k].y(), s.shape.Height());
}

Body BodyOf(const world::Solid& s) {
  Body b{s.id, s.world_T_body.translation().z() + s.shape.Height(), {}};
  for (std::size_t k = 0; k < s.top_marks.size(); ++k)
    b.marks.push_back(MarkInWorld(s, k).head<2>());
  return b;
}

double Depth(const CameraFrame& f, const world::Solid& s) {
  return f.world_T_camera.translation().z() - (s.world_T_body.translation().z() + s.shape.Height());
}

TEST(MarkDetectionTest, EveryMarkIsFoundToAFractionOfAPixel) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const scene::Scene s = Blocks(seed, 4);
    const world::Snapshot w = world::SnapshotAtRest(s);
    devices::EmulatedCamera camera([&] { return w; }, s.devices.camera, s.Seed());
    const CameraFrame f = *camera.Capture().value;
    const auto found = observe::DetectMarks(f, Depth(f, w.solids[0]));
    std::size_t marks = 0;
    for (const world::Solid& solid : w.solids) {
      for (std::size_t k = 0; k < solid.top_marks.size(); ++k, ++marks) {
        const Eigen::Vector3d truth = MarkInWorld(solid, k);
        const Eigen::Vector2d px = f.Project(truth);
        double nearest = 1e9;
        Eigen::Vector2d at = Eigen::Vector2d::Zero();
        for (const auto& m : found) {
          if ((m.pixel - px).norm() < nearest) nearest = (m.pixel - px).norm(), at = m.pixel;
        }
        EXPECT_LT(nearest, kNoisyCentroidTolPx) << solid.id << " mark " << k << ", seed " << seed;
        const Eigen::Vector3d on_top = observe::PixelOnPlane(f, at, truth.z());
        EXPECT_LT((on_top - truth).head<2>().norm(), kMarkTolM) << solid.id << " mark " << k;
      }
    }
    EXPECT_EQ(found.size(), marks) << "nothing but the marks is taken for a mark, seed " << seed;
  }
}

// Over the random generator's scenes, nothing but a whole mark is taken for
// one: not the corner of a shaded side (random-7, -8, -20, -24: 11 px and
// more from any mark), nor a mark that a higher edge cuts (random-1, -14),
// whose centroid lies 2 px off. Whole marks near a top's edge lie up to 1.1
// px off (the median background there takes in the darker side), so the
// bound here is 1.5 px; marks on open tops are held to 0.3 px above.
constexpr double kWholeMarkTolPx = 1.5;

TEST(MarkDetectionTest, NoShadedSideOrCutMarkIsTakenForAMark) {
  int true_marks = 0, found_right = 0;
  for (int seed = 1; seed <= 40; ++seed) {
    const scene::Scene s = hv::testing::RandomScene(seed);
    const world::Snapshot w = world::SnapshotAtRest(s);
    devices::EmulatedCamera camera([&] { return w; }, s.devices.camera, s.Seed());
    const CameraFrame f = *camera.Capture().value;
    double depth = 0;  // to the mean top, as the scan takes it
    for (const auto& solid : w.solids)
      depth += Depth(f, solid) / static_cast<double>(w.solids.size());
    std::vector<Eigen::Vector2d> truth;
    for (const auto& solid : w.solids)
      for (std::size_t k = 0; k < solid.top_marks.size(); ++k)
        truth.push_back(f.Project(MarkInWorld(solid, k)));
    true_marks += static_cast<int>(truth.size());
    for (const auto& m : observe::DetectMarks(f, depth)) {
      double nearest = 1e9;
      for (const auto& t : truth) nearest = std::min(nearest, (m.pixel - t).norm());
      EXPECT_LT(nearest, kWholeMarkTolPx)
          << "random-" << seed << ": a blob at " << m.pixel.transpose() << " is no whole mark ("
          << nearest << " px off)";
      found_right += nearest < kWholeMarkTolPx;
    }
  }
  // The rest are hidden under higher objects' edges (12 of 639).
  EXPECT_GE(found_right, 0.97 * true_marks);
}

// The tracker searches only around predicted marks; that must lose nothing:
// every mark centred within a region is found exactly as in the whole frame.
TEST(MarkDetectionTest, SearchingAroundPredictionsFindsWhatTheWholeFrameFinds) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> off(-kGateM, kGateM);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const scene::Scene s = Blocks(seed, 4);
    const world::Snapshot w = world::SnapshotAtRest(s);
    devices::EmulatedCamera camera([&] { return w; }, s.devices.camera, s.Seed());
    const CameraFrame f = *camera.Capture().value;
    const double depth = Depth(f, w.solids[0]);
    const auto whole = observe::DetectMarks(f, depth);
    // Regions one gate around predictions up to a gate off the truth, as the
    // tracker builds them; only some blocks are searched.
    std::vector<observe::PixelRect> regions;
    for (std::size_t i = 0; i < w.solids.size(); i += 2) {
      const world::Solid& solid = w.solids[i];
      for (std::size_t k = 0; k < solid.top_marks.size(); ++k) {
        const Eigen::Vector3d p = MarkInWorld(solid, k) + Eigen::Vector3d(off(rng), off(rng), 0);
        const Eigen::Vector2d lo = f.Project(p - Eigen::Vector3d(kGateM, kGateM, 0));
        const Eigen::Vector2d hi = f.Project(p + Eigen::Vector3d(kGateM, kGateM, 0));
        regions.push_back({static_cast<int>(std::floor(std::min(lo.x(), hi.x()))),
                           static_cast<int>(std::floor(std::min(lo.y(), hi.y()))),
                           static_cast<int>(std::ceil(std::max(lo.x(), hi.x()))),
                           static_cast<int>(std::ceil(std::max(lo.y(), hi.y())))});
      }
    }
    const auto part = observe::DetectMarksIn(f, depth, regions);
    int inside = 0;
    for (const auto& m : whole) {
      bool in_a_region = false;
      for (const auto& r : regions)
        in_a_region = in_a_region || (m.pixel.x() >= r.x0 && m.pixel.x() < r.x1 &&
                                      m.pixel.y() >= r.y0 && m.pixel.y() < r.y1);
      if (!in_a_region) continue;
      ++inside;
      double nearest = 1e9;
      for (const auto& q : part) nearest = std::min(nearest, (q.pixel - m.pixel).norm());
      EXPECT_LT(nearest, 1e-9) << "seed " << seed << ", mark at " << m.pixel.transpose();
    }
    EXPECT_GE(inside, 8) << "two blocks' marks lie in the regions, seed " << seed;
  }
}

// A block slid 30 mm while turning 12 degrees, filmed every 2 mm; the finger
// covers one of its marks for a stretch of frames, and with the occlusion
// fault on a mark may be gone from every frame.
struct PushedBlock {
  world::Snapshot start;
  std::vector<CameraFrame> frames;
  model::Motion2 truth;  // of the block, world frame, first frame to last
};

PushedBlock FilmPush(double occluded_fraction) {
  const scene::Scene s = Blocks(3, 1);
  PushedBlock out;
  out.start = world::SnapshotAtRest(s);
  world::Snapshot now = out.start;
  std::optional<Eigen::Vector3d> finger;
  devices::EmulatedCamera camera([&] { return now; }, s.devices.camera, s.Seed());
  camera.set_finger([&] { return finger; });
  camera.set_faults({occluded_fraction, false});
  const world::Solid& block = out.start.solids[0];
  const Eigen::Vector3d c = block.world_T_body.translation();
  const Eigen::Vector3d hidden = MarkInWorld(block, 0);
  constexpr int kSteps = 15;
  out.truth = model::Motion2{};
  out.truth.theta = 12.0 * M_PI / 180;
  const Eigen::Vector2d slide(0.03, 0.0);
  for (int i = 0; i <= kSteps; ++i) {
    const double a = static_cast<double>(i) / kSteps;
    // A turn about the block's centre, then the slide.
    Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
    move.translate(c + Eigen::Vector3d(a * slide.x(), a * slide.y(), 0));
    move.rotate(Eigen::AngleAxisd(a * out.truth.theta, Eigen::Vector3d::UnitZ()));
    move.translate(-c);
    now.solids[0].world_T_body = move * block.world_T_body;
    // The finger hovers over mark 0 in the middle third of the push.
    finger = (i > kSteps / 3 && i < 2 * kSteps / 3)
                 ? std::optional<Eigen::Vector3d>(move * hidden + Eigen::Vector3d(0, 0, 0.01))
                 : std::nullopt;
    out.frames.push_back(camera.Render(now, finger, 0.2 * i));
  }
  // The whole move as a world motion: p -> R (p - c) + c + slide.
  const Eigen::Rotation2Dd r(out.truth.theta);
  const Eigen::Vector2d t = c.head<2>() + slide - (r * c.head<2>());
  out.truth.t = t;
  return out;
}

void ExpectMotionNear(const model::Motion2& got, const model::Motion2& want) {
  EXPECT_NEAR(got.theta, want.theta, 0.3 * M_PI / 180);
  EXPECT_LT((got.t - want.t).norm(), 0.5e-3);
}

TEST(MarkTrackTest, APushedBlockIsFollowedThroughTheFingersShadow) {
  const PushedBlock push = FilmPush(0.0);
  const Body body = BodyOf(push.start.solids[0]);
  ASSERT_EQ(body.marks.size(), 4u);
  // The finger does hide mark 0 mid-push.
  const CameraFrame& mid = push.frames[push.frames.size() / 2];
  EXPECT_EQ(observe::DetectMarks(mid, Depth(mid, push.start.solids[0])).size(), 3u);
  const TrackResult r = TrackMarks(push.frames, {body});
  ASSERT_EQ(r.bodies.size(), 1u);
  const BodyTrack& t = r.bodies[0];
  ASSERT_EQ(t.path.size(), push.frames.size());
  EXPECT_EQ(t.frames_coasted, 0) << "three marks stay in view under the finger";
  for (std::size_t k = 0; k < body.marks.size(); ++k) {
    ASSERT_TRUE(t.first[k] && t.last[k]) << "mark " << k << " found again after the finger left";
    EXPECT_LT((*t.last[k] - motion::Apply(push.truth, body.marks[k])).norm(), kMarkTolM)
        << "mark " << k;
  }
  ExpectMotionNear(t.path.back(), push.truth);
  motion::Points2 before, after;
  t.Pairs(&before, &after);
  const auto fit = motion::FitClosedForm(before, after);
  ASSERT_TRUE(fit.ok()) << fit.error;
  ExpectMotionNear(fit.value->motion, push.truth);
}

TEST(MarkTrackTest, AMarkLostForGoodIsAbsentAndTheRestCarryTheMotion) {
  const PushedBlock push = FilmPush(0.3);  // seed 3: hides one of the block's four marks
  const Body body = BodyOf(push.start.solids[0]);
  const TrackResult r = TrackMarks(push.frames, {body});
  const BodyTrack& t = r.bodies[0];
  int lost = 0;
  for (std::size_t k = 0; k < body.marks.size(); ++k) {
    if (!t.last[k]) {
      ++lost;
      EXPECT_FALSE(t.first[k]) << "a mark never seen is not made up later";
      continue;
    }
    EXPECT_LT((*t.last[k] - motion::Apply(push.truth, body.marks[k])).norm(), kMarkTolM);
  }
  EXPECT_GE(lost, 1) << "the fault hid a mark (else this test checks nothing new)";
  ExpectMotionNear(t.path.back(), push.truth);
}

// Its marks out of sight for most of a push (here the block is simply not
// rendered), a body coasts on its last speed and its prediction runs off past
// where it stopped; in the frame after the push it is searched for again from
// where its marks last put it.
TEST(MarkTrackTest, ABodyLostUntilThePushEndedIsFoundAgainWhereItStopped) {
  const scene::Scene s = Blocks(3, 1);
  const world::Snapshot start = world::SnapshotAtRest(s);
  world::Snapshot now = start;
  devices::EmulatedCamera camera([&] { return now; }, s.devices.camera, s.Seed());
  const world::Solid& block = start.solids[0];
  auto moved_by = [&](double x) {
    world::Snapshot w = start;
    w.solids[0].world_T_body.pretranslate(Eigen::Vector3d(x, 0, 0));
    return w;
  };
  std::vector<CameraFrame> frames;
  // At the finger's 4 mm a frame for two frames, then out of sight for 25 (a
  // coasted prediction goes on 100 mm more), then at rest 24 mm from the start.
  frames.push_back(camera.Render(moved_by(0), std::nullopt, 0.0));
  frames.push_back(camera.Render(moved_by(0.004), std::nullopt, 0.2));
  frames.push_back(camera.Render(moved_by(0.008), std::nullopt, 0.4));
  world::Snapshot empty = start;
  empty.solids.clear();
  for (int i = 0; i < 25; ++i) frames.push_back(camera.Render(empty, std::nullopt, 0.6 + 0.2 * i));
  frames.push_back(camera.Render(moved_by(0.024), std::nullopt, 5.6));
  const Body body = BodyOf(block);

  const TrackResult r = TrackMarks(frames, {body});
  const BodyTrack& t = r.bodies[0];
  EXPECT_GE(t.frames_coasted, 25);
  int found = 0;
  for (std::size_t k = 0; k < body.marks.size(); ++k) {
    if (!t.last[k]) continue;
    ++found;
    EXPECT_LT((*t.last[k] - (body.marks[k] + Eigen::Vector2d(0.024, 0))).norm(), kMarkTolM)
        << "mark " << k;
  }
  EXPECT_EQ(found, static_cast<int>(body.marks.size()));
  // Without the wider search in the last frame it stays lost.
  TrackOptions narrow;
  narrow.last_frame_search_m = 0;
  int narrow_found = 0;
  const auto nr = TrackMarks(frames, {body}, narrow);
  for (const auto& p : nr.bodies[0].last) narrow_found += p.has_value();
  EXPECT_LT(narrow_found, 2);
}

// Followed frame by frame through the push, a body spins away in the last
// frame (random-112's bounded child, freed at the end of its check push):
// none of its marks is in a gate there, nor near its prediction, and it is
// searched for as one that coasted would be.
TEST(MarkTrackTest, ABodyThatSpunAwayInTheLastFrameIsFoundWhereItStopped) {
  const scene::Scene s = Blocks(3, 1);
  const world::Snapshot start = world::SnapshotAtRest(s);
  devices::EmulatedCamera camera([&] { return start; }, s.devices.camera, s.Seed());
  const Eigen::Vector3d c = start.solids[0].world_T_body.translation();
  auto moved = [&](const Eigen::Vector2d& slide, double turn) {
    world::Snapshot w = start;
    w.solids[0].world_T_body = Eigen::Translation3d(c + Eigen::Vector3d(slide.x(), slide.y(), 0)) *
                               Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) *
                               Eigen::Translation3d(-c) * start.solids[0].world_T_body;
    return w;
  };
  std::vector<CameraFrame> frames;
  for (int i = 0; i <= 5; ++i)
    frames.push_back(camera.Render(moved({0.002 * i, 0}, 0), std::nullopt, i));
  // Its centre 27 mm off its pace, beyond the search around the prediction
  // (and unlike the spacing of its marks, which would put one on another's).
  const double kTurn = 10.0 * M_PI / 180;
  const Eigen::Vector2d kEnd(0.036, 0.012);
  frames.push_back(camera.Render(moved(kEnd, kTurn), std::nullopt, 6));
  const Body body = BodyOf(start.solids[0]);
  model::Motion2 truth;
  truth.theta = kTurn;
  truth.t = c.head<2>() + kEnd - Eigen::Rotation2Dd(kTurn) * c.head<2>();

  const BodyTrack t = TrackMarks(frames, {body}).bodies[0];
  EXPECT_EQ(t.frames_coasted, 0) << "followed in every frame, the last by the search";
  int found = 0;
  for (std::size_t k = 0; k < body.marks.size(); ++k) {
    if (!t.last[k]) continue;
    ++found;
    EXPECT_LT((*t.last[k] - motion::Apply(truth, body.marks[k])).norm(), kMarkTolM) << "mark " << k;
  }
  EXPECT_GE(found, 3);
  TrackOptions narrow;
  narrow.last_frame_search_m = 0;
  int narrow_found = 0;
  const TrackResult narrow_result = TrackMarks(frames, {body}, narrow);
  for (const auto& p : narrow_result.bodies[0].last) narrow_found += p.has_value();
  EXPECT_LT(narrow_found, 2) << "the gates alone found it: the test shows nothing";
}

// A frame of `start` with its first solid turned by `theta` about its base
// centre and shifted by `shift`.
CameraFrame TurnedBlock(devices::EmulatedCamera& camera, const world::Snapshot& start, double theta,
                        const Eigen::Vector2d& shift) {
  const world::Solid& block = start.solids[0];
  const Eigen::Vector3d c = block.world_T_body.translation();
  world::Snapshot w = start;
  w.solids[0].world_T_body = Eigen::Translation3d(c + Eigen::Vector3d(shift.x(), shift.y(), 0)) *
                             Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
                             Eigen::Translation3d(-c) * block.world_T_body;
  return camera.Render(w, std::nullopt, 1.0);
}

// A round body's outline gives where its centre went but not its turn; its
// marks in the frame after the push give the turn about that centre, even
// where the centre is known only to a fraction of a millimetre.
TEST(MarkTrackTest, ATurnAboutAKnownCentreIsFoundFromTheMarksInView) {
  const scene::Scene s = Blocks(5, 1);
  const world::Snapshot start = world::SnapshotAtRest(s);
  devices::EmulatedCamera camera([&] { return start; }, s.devices.camera, s.Seed());
  const world::Solid& block = start.solids[0];
  const Body body = BodyOf(block);
  const Eigen::Vector3d c = block.world_T_body.translation();
  auto turned = [&](double theta, const Eigen::Vector2d& shift) {
    return TurnedBlock(camera, start, theta, shift);
  };
  const Eigen::Vector2d shift(0.02, 0.01);
  const Eigen::Vector2d outline_error(0.0003, -0.0002);
  const CameraFrame after = turned(0.3, shift);
  const auto t = TurnAboutKnownCentre(after, body, c.head<2>(), c.head<2>() + shift + outline_error,
                                      {}, 0.001, M_PI / 3);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->marks, static_cast<int>(body.marks.size()));
  EXPECT_NEAR(t->theta, 0.3, 0.02);  // about a centre 0.36 mm off, marks 20 mm or more out
  // The marks themselves, fitted rigidly, give the turn to the marks' noise.
  auto f = motion::FitClosedForm(t->before, t->after);
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(f.value->motion.theta, 0.3, 0.002);
  EXPECT_LT((motion::Apply(f.value->motion, c.head<2>()) - (c.head<2>() + shift)).norm(),
            kMarkTolM);
  // Marks another body holds are not its own.
  std::vector<Eigen::Vector2d> taken;
  for (const auto& p : t->after) taken.push_back(after.Project({p.x(), p.y(), body.top_height_m}));
  const auto none =
      TurnAboutKnownCentre(after, body, c.head<2>(), c.head<2>() + shift, taken, 0.001, M_PI / 3);
  EXPECT_TRUE(!none || none->marks == 0);
  // A turn beyond the largest looked for is not taken for a smaller one that
  // all its marks agree with.
  const auto far = TurnAboutKnownCentre(turned(1.4, shift), body, c.head<2>(), c.head<2>() + shift,
                                        {}, 0.001, M_PI / 3);
  EXPECT_TRUE(!far || far->marks < static_cast<int>(body.marks.size()));
}

// A body whose tracked marks no longer keep their shape (they hopped onto each
// other's places in a fast turn) is found afresh in the frame after the push:
// its whole pattern, however far it turned, where detections hold it.
TEST(MarkTrackTest, APatternIsFoundAfreshHoweverFarItTurned) {
  const scene::Scene s = Blocks(5, 1);
  const world::Snapshot start = world::SnapshotAtRest(s);
  devices::EmulatedCamera camera([&] { return start; }, s.devices.camera, s.Seed());
  const world::Solid& block = start.solids[0];
  const Body body = BodyOf(block);
  ASSERT_GE(body.marks.size(), 3u);
  const Eigen::Vector3d c = block.world_T_body.translation();
  const Eigen::Vector2d shift(-0.03, 0.012);
  const double theta = -1.37;  // random-93's carrier: 78 degrees
  const CameraFrame after = TurnedBlock(camera, start, theta, shift);
  const auto found = FindPattern(after, body, c.head<2>(), 0.1, {}, 0.001, 3);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->marks, static_cast<int>(body.marks.size()));
  EXPECT_NEAR(found->motion.theta, theta, 0.002);
  EXPECT_LT((motion::Apply(found->motion, c.head<2>()) - (c.head<2>() + shift)).norm(), kMarkTolM);
  EXPECT_LT(found->rms_m, kMarkTolM);
  // Marks another body holds are not its own.
  std::vector<Eigen::Vector2d> taken;
  for (const auto& p : found->after)
    taken.push_back(after.Project({p.x(), p.y(), body.top_height_m}));
  EXPECT_FALSE(FindPattern(after, body, c.head<2>(), 0.1, taken, 0.001, 2));
  // Out of reach, or fewer marks in view than asked for: nothing.
  EXPECT_FALSE(FindPattern(after, body, c.head<2>() + Eigen::Vector2d(0.3, 0), 0.05, {}, 0.001, 2));
  EXPECT_FALSE(FindPattern(after, body, c.head<2>(), 0.1, {}, 0.001,
                           static_cast<int>(body.marks.size()) + 1));
}

// A tall child that slides over its carrier hides part of a carrier's mark
// behind its side: that mark is read some tenths of a millimetre off. Among
// three marks it must not turn the carrier's robust fit (random-165: a fixed
// box's fit turned 6.5 mrad as its cylinder slid 12 mm along its rail, and
// the cylinder seemed to turn on it).
TEST(MarkTrackTest, ACarrierMarkHalfHiddenByItsTallChildDoesNotTurnTheCarrier) {
  const scene::Scene s = testing::RandomScene(165);
  ASSERT_EQ(s.objects.size(), 4u);
  ASSERT_EQ(s.objects[3].on, s.objects[2].id);  // a tall cylinder on a fixed box
  const world::Snapshot start = world::SnapshotAtRest(s);
  world::Snapshot now = start;
  devices::EmulatedCamera camera([&] { return now; }, s.devices.camera, s.Seed());
  const std::vector<Body> bodies = {BodyOf(start.solids[2]), BodyOf(start.solids[3])};
  std::vector<CameraFrame> frames;
  // The cylinder slides 12 mm along its rail in 2 mm steps; the box stays.
  for (int step = 0; step <= 6; ++step) {
    const Eigen::Vector2d along =
        0.002 * step * s.objects[3].constraint.rail_direction.normalized();
    now = start;
    now.solids[3].world_T_body.pretranslate(Eigen::Vector3d(along.x(), along.y(), 0));
    frames.push_back(camera.Render(now, std::nullopt, step));
  }
  const TrackResult r = TrackMarks(frames, bodies);
  motion::Points2 before, after;
  r.bodies[0].Pairs(&before, &after);
  ASSERT_GE(before.size(), 3u) << "the box keeps three marks in view";
  // The mechanism: one mark moved that did not, so a plain fit turns.
  double worst = 0;
  for (std::size_t k = 0; k < before.size(); ++k)
    worst = std::max(worst, (after[k] - before[k]).norm());
  EXPECT_GT(worst, 0.0003) << "no mark of the box was read off: the test shows nothing";
  motion::RobustFitOptions o;
  o.sigma_m = 3e-5;  // the explorer's residual noise at 1x
  const auto robust = motion::FitRobust(before, after, o);
  ASSERT_TRUE(robust.ok()) << robust.error;
  EXPECT_LT(std::abs(robust.value->motion.theta), 5e-4) << "the box did not turn";
  for (const auto& p : before)
    EXPECT_LT((motion::Apply(robust.value->motion, p) - p).norm(), 1e-4) << "nor move";
}

// Two blocks the volume took for one object: one slides a little, the other
// turns 35 degrees in the last frame, so far that none of its marks lies in
// the gate of the body's motion or of its own. In the frame after the push
// they are searched for as a pattern of their own, and then show the second
// motion that splits the node.
TEST(MarkTrackTest, MarksOfAPartThatTurnedAwayAreFoundAgainAfterThePush) {
  scene::Scene s = Blocks(5, 2);
  s.objects[1].shape = s.objects[0].shape;  // one top height, as one node has
  s.objects[1].pose.x = s.objects[0].pose.x + 0.06;
  const world::Snapshot start = world::SnapshotAtRest(s);
  devices::EmulatedCamera camera([&] { return start; }, s.devices.camera, s.Seed());
  const Eigen::Vector3d c1 = start.solids[1].world_T_body.translation();
  const double kTurn = 35.0 * M_PI / 180;
  auto moved = [&](double slide, double turn) {
    world::Snapshot w = start;
    w.solids[0].world_T_body.pretranslate(Eigen::Vector3d(slide, 0, 0));
    w.solids[1].world_T_body = Eigen::Translation3d(c1) *
                               Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) *
                               Eigen::Translation3d(-c1) * start.solids[1].world_T_body;
    return w;
  };
  const std::vector<CameraFrame> frames = {camera.Render(moved(0, 0), std::nullopt, 0.0),
                                           camera.Render(moved(0.002, 0.05), std::nullopt, 0.2),
                                           camera.Render(moved(0.004, kTurn), std::nullopt, 0.4)};
  Body merged = BodyOf(start.solids[0]);
  const Body second = BodyOf(start.solids[1]);
  const std::size_t own = merged.marks.size();
  for (const auto& p : second.marks) merged.marks.push_back(p);
  ASSERT_EQ(merged.marks.size(), 8u);

  model::Motion2 turned;
  turned.theta = kTurn;
  turned.t = c1.head<2>() - Eigen::Rotation2Dd(kTurn) * c1.head<2>();
  const BodyTrack t = TrackMarks(frames, {merged}).bodies[0];
  for (std::size_t k = own; k < merged.marks.size(); ++k) {
    ASSERT_TRUE(t.last[k]) << "mark " << k << " of the turned block";
    EXPECT_LT((*t.last[k] - motion::Apply(turned, merged.marks[k])).norm(), kMarkTolM)
        << "mark " << k;
  }
  motion::Points2 before, after;
  t.Pairs(&before, &after);
  const auto groups = learn::FindSecondMotion(before, after, learn::SecondMotionOptions{});
  ASSERT_TRUE(groups) << "the two motions part the marks";
  EXPECT_EQ(groups->size(), own);

  // Without the search after the push the turned block's marks stay lost.
  TrackOptions narrow;
  narrow.last_frame_search_m = 0;
  const BodyTrack nt = TrackMarks(frames, {merged}, narrow).bodies[0];
  int found = 0;
  for (std::size_t k = own; k < merged.marks.size(); ++k) found += nt.last[k].has_value();
  EXPECT_LT(found, 2) << "the gates alone found them: the test shows nothing";
}

// The mark noise is measured on two frames of a still scene before the first
// push. A body that moved between them (or a mark matched to a neighbour's)
// is not noise: it must not inflate the estimate that every threshold uses.
TEST(MarkNoiseTest, ABodyThatMovedBetweenTheStillFramesIsNotNoise) {
  const scene::Scene s = Blocks(2, 4);
  const world::Snapshot still = world::SnapshotAtRest(s);
  world::Snapshot now = still;
  devices::EmulatedCamera camera([&] { return now; }, s.devices.camera, s.Seed());
  std::vector<Body> bodies;
  for (const auto& solid : still.solids) bodies.push_back(BodyOf(solid));
  const CameraFrame a = camera.Render(still, std::nullopt, 0),
                    b = camera.Render(still, std::nullopt, 0);
  now.solids[0].world_T_body.pretranslate(Eigen::Vector3d(0.002, 0.001, 0));
  const CameraFrame moved = camera.Render(now, std::nullopt, 0);
  const auto quiet = MarkNoiseFromStillFrames(a, b, bodies);
  const auto nudged = MarkNoiseFromStillFrames(a, moved, bodies);
  ASSERT_TRUE(quiet && nudged);
  // 2 DN of noise on a mark of ~8 px at ~0.6 mm per px: a few micrometres.
  EXPECT_GT(*quiet, 1e-6);
  EXPECT_LT(*quiet, 20e-6);
  // A quarter of the marks 2.2 mm off would make the plain mean 0.55 mm.
  EXPECT_LT(*nudged, 1.5 * *quiet) << "quiet " << *quiet << " m";
}

}  // namespace
}  // namespace hv::track
