// Outline tracking: the motion of a body without visible marks, from two
// emulated top-view range images, against the motion the scene was given;
// and what such an image shows a push left behind.
#include "solver/track/outline_tracker.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "devices/range_sensor/range_sensor.h"
#include "solver/learn/model_update.h"
#include "solver/motion/rigid_fit.h"
#include "solver/observe/viewpoints.h"

namespace hv::track {
namespace {

// The range sensor's pixels are 1.5 mm x 3.1 mm on the table seen from the
// top view: a fit over the whole outline lands within half the coarser one
// (over 60 random boxes the worst corner was 1.3 mm off, most under 0.7 mm).
constexpr double kPointToleranceM = 0.0015;

RangeImage TopImage(const scene::Scene& s) {
  const world::Snapshot w = world::SnapshotAtRest(s);
  devices::EmulatedRangeSensor sensor([&] { return w; }, s.devices.range_sensor, s.Seed());
  auto r = sensor.Capture(*devices::StandardViewpoint("top"));
  EXPECT_TRUE(r.ok()) << r.error;
  return r.ok() ? *r.value : RangeImage{};
}

Polygon2 BoxFootprint(const scene::SceneObject& o) {
  const double c = std::cos(o.pose.yaw), sn = std::sin(o.pose.yaw);
  const double hx = o.shape.box_size.x() / 2, hy = o.shape.box_size.y() / 2;
  Polygon2 p;
  for (const auto& [x, y] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}})
    p.push_back({o.pose.x + c * x - sn * y, o.pose.y + sn * x + c * y});
  return p;
}

// The largest distance between where the fitted and the true motion put the
// footprint's corners.
double CornerError(const Polygon2& corners, const model::Motion2& fitted, const scene::Pose2& from,
                   const scene::Pose2& to) {
  model::Motion2 truth;
  truth.theta = to.yaw - from.yaw;
  const Eigen::Vector2d a(from.x, from.y), b(to.x, to.y);
  truth.t = b - Eigen::Rotation2Dd(truth.theta) * a;
  double worst = 0;
  for (const auto& p : corners)
    worst = std::max(worst, (motion::Apply(fitted, p) - motion::Apply(truth, p)).norm());
  return worst;
}

scene::Scene OneBox(double sx, double sy, double h, const scene::Pose2& pose, std::int64_t seed) {
  scene::Scene s;
  s.name = "outline";
  scene::SceneObject o;
  o.id = "box";
  o.shape = scene::Shape::Box(sx, sy, h);
  o.pose = pose;
  o.mass = 0.3;
  s.objects = {o};
  s.seed = seed;
  return s;
}

scene::Scene OneDisc(double radius, double h, const scene::Pose2& pose, std::int64_t seed) {
  scene::Scene s = OneBox(0, 0, 0, pose, seed);
  s.objects[0].id = "disc";
  s.objects[0].shape = scene::Shape::Cylinder(radius, h);
  s.objects[0].mass = 0.2;
  return s;
}

// A disc's footprint as the scan gives it: 16 points on its rim.
Polygon2 DiscFootprint(const scene::Pose2& at, double radius) {
  Polygon2 fp;
  for (int k = 0; k < 16; ++k)
    fp.push_back({at.x + radius * std::cos(k * M_PI / 8), at.y + radius * std::sin(k * M_PI / 8)});
  return fp;
}

// A block under a larger disk that overhangs it on every side.
scene::Scene CoveredBox(const scene::Pose2& p, std::int64_t seed) {
  scene::Scene s = OneBox(0.045, 0.04, 0.045, p, seed);
  scene::SceneObject top;
  top.id = "disk";
  top.on = "box";
  top.shape = scene::Shape::Cylinder(0.03, 0.06);
  top.pose = {p.x, p.y, 0.0};
  top.mass = 0.1;
  s.objects.push_back(top);
  return s;
}

// A box of random size moved at random, by up to 40 mm and 0.6 rad: the
// scene before (`a`) and after (`b`) the move.
struct MovedBox {
  scene::Pose2 from, to;
  scene::Scene a, b;
};
MovedBox RandomMovedBox(std::mt19937_64* rng, int trial) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double sx = 0.05 + 0.05 * std::abs(u(*rng)), sy = 0.03 + 0.04 * std::abs(u(*rng));
  MovedBox m;
  m.from = {0.1 * u(*rng), 0.1 * u(*rng), M_PI * u(*rng)};
  m.to = {m.from.x + 0.04 * u(*rng), m.from.y + 0.04 * u(*rng), m.from.yaw + 0.6 * u(*rng)};
  m.a = OneBox(sx, sy, 0.04, m.from, trial + 1);
  m.b = OneBox(sx, sy, 0.04, m.to, trial + 100);
  return m;
}

TEST(OutlineTest, ARandomlyMovedBoxIsFoundWhereItWent) {
  std::mt19937_64 rng(11);
  double worst = 0, sum2 = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const MovedBox mb = RandomMovedBox(&rng, trial);
    const Polygon2 fp = BoxFootprint(mb.a.objects[0]);
    auto m = TrackOutline(TopImage(mb.a), TopImage(mb.b), fp, 0.0, 0.04, /*round=*/false);
    ASSERT_TRUE(m.ok()) << "trial " << trial << ": " << m.error;
    const double e = CornerError(fp, m.value->motion, mb.from, mb.to);
    worst = std::max(worst, e);
    sum2 += e * e;
    EXPECT_LT(e, kPointToleranceM) << "trial " << trial;
    EXPECT_GE(m.value->sigma_m, 4e-4);
    EXPECT_LT(m.value->sigma_m, kPointToleranceM);
  }
  std::printf("outline_corner_error_mm_rms=%.3f max=%.3f\n", std::sqrt(sum2 / 60) * 1e3,
              worst * 1e3);
}

// A box's footprint grown by `by_m` on every side, as a carving may leave it
// (the voxels next to the outline are kept where no ray showed them empty).
Polygon2 GrownFootprint(scene::SceneObject o, double by_m) {
  o.shape.box_size.x() += 2 * by_m;
  o.shape.box_size.y() += 2 * by_m;
  return BoxFootprint(o);
}

TEST(OutlineTest, AMovedBoxIsLocatedByItsFootprintInOneImageTakenAfter) {
  // No image before the push: the footprint the model has is fitted to the
  // outline of the image after it. Exactly, and grown by 1.5 mm as a
  // carving may leave it, which the fit's sigma must then allow for (the
  // grown footprint slides towards the sides the sensor sees: up to 2.5 mm).
  std::mt19937_64 rng(23);
  double worst = 0, worst_grown = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const MovedBox mb = RandomMovedBox(&rng, trial);
    const Polygon2 fp = BoxFootprint(mb.a.objects[0]);
    const RangeImage after = TopImage(mb.b);
    auto m = LocateFootprint(after, fp, 0.0, 0.04, /*round=*/false);
    ASSERT_TRUE(m.ok()) << "trial " << trial << ": " << m.error;
    const double e = CornerError(fp, m.value->motion, mb.from, mb.to);
    worst = std::max(worst, e);
    EXPECT_LT(e, kPointToleranceM) << "trial " << trial;
    EXPECT_GE(m.value->sigma_m, 1e-3);
    auto g = LocateFootprint(after, GrownFootprint(mb.a.objects[0], 0.0015), 0.0, 0.04, false);
    ASSERT_TRUE(g.ok()) << "trial " << trial << " (grown): " << g.error;
    const double eg = CornerError(fp, g.value->motion, mb.from, mb.to);
    worst_grown = std::max(worst_grown, eg);
    EXPECT_LT(eg, 2 * kPointToleranceM) << "trial " << trial << " (grown)";
    EXPECT_LT(eg, 3 * g.value->sigma_m) << "trial " << trial << " (grown)";
  }
  std::printf("footprint_corner_error_mm_max=%.3f grown_by_1.5mm=%.3f\n", worst * 1e3,
              worst_grown * 1e3);
}

TEST(OutlineTest, LocatingAFootprintRefusesASideViewAndNoFootprintWithAReason) {
  const scene::Pose2 at{0.02, -0.03, 0.4};
  const scene::Scene s = OneBox(0.06, 0.04, 0.04, at, 7);
  const RangeImage top = TopImage(s);
  auto none = LocateFootprint(top, {}, 0.0, 0.04, false);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error.find("no footprint"), std::string::npos) << none.error;
  RangeImage side = top;
  side.world_T_sensor = Eigen::Isometry3d::Identity();  // looking up: not from the top
  auto from_side = LocateFootprint(side, BoxFootprint(s.objects[0]), 0.0, 0.04, false);
  ASSERT_FALSE(from_side.ok());
  EXPECT_NE(from_side.error.find("from the top"), std::string::npos) << from_side.error;
}

TEST(OutlineTest, AFootprintIsLocatedUnderAChildAndNotWhereNothingFitsIt) {
  // The carrier of the test below, its top partly covered by a block on it,
  // pushed by 25 mm and turned by 0.3 rad; and a block under a disk that
  // hides it from the top, which must fail rather than fit anything.
  const scene::Pose2 from{-0.05, 0.03, 0.2}, to{-0.03, 0.045, 0.5};
  scene::Scene b = OneBox(0.10, 0.07, 0.03, to, 2);
  scene::SceneObject top;
  top.id = "top";
  top.on = "box";
  top.shape = scene::Shape::Box(0.06, 0.05, 0.03);
  top.pose = {to.x + 0.005, to.y, to.yaw + 0.4};
  top.mass = 0.1;
  b.objects.push_back(top);
  const Polygon2 fp = BoxFootprint(OneBox(0.10, 0.07, 0.03, from, 1).objects[0]);
  auto m = LocateFootprint(TopImage(b), fp, 0.0, 0.03, false);
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_LT(CornerError(fp, m.value->motion, from, to), kPointToleranceM);

  const scene::Pose2 cfrom{-0.15, -0.15, -1.2}, cto{-0.13, -0.16, -0.9};
  const Polygon2 cfp = BoxFootprint(CoveredBox(cfrom, 4).objects[0]);
  // (Without the share of the footprint it must explain, it fits 50 of its
  // 170 points 23 mm off.)
  auto covered = LocateFootprint(TopImage(CoveredBox(cto, 5)), cfp, 0.0, 0.045, false);
  ASSERT_FALSE(covered.ok());
  EXPECT_NE(covered.error.find("footprint"), std::string::npos) << covered.error;
}

TEST(OutlineTest, ABoxThatStayedStillHasNoMotionAndACoveredTopStillShowsItsOutline) {
  // A carrier with a smaller block on it, pushed by 25 mm and turned by 0.3 rad.
  const scene::Pose2 from{-0.05, 0.03, 0.2}, to{-0.03, 0.045, 0.5};
  auto with_top = [](const scene::Pose2& p, std::int64_t seed) {
    scene::Scene s = OneBox(0.10, 0.07, 0.03, p, seed);
    scene::SceneObject top;
    top.id = "top";
    top.on = "box";
    top.shape = scene::Shape::Box(0.06, 0.05, 0.03);
    top.pose = {p.x + 0.005, p.y, p.yaw + 0.4};
    top.mass = 0.1;
    s.objects.push_back(top);
    return s;
  };
  const scene::Scene a = with_top(from, 1), b = with_top(to, 2), still = with_top(from, 3);
  const Polygon2 fp = BoxFootprint(a.objects[0]);
  auto moved = TrackOutline(TopImage(a), TopImage(b), fp, 0.0, 0.03, false);
  ASSERT_TRUE(moved.ok()) << moved.error;
  EXPECT_LT(CornerError(fp, moved.value->motion, from, to), kPointToleranceM);
  auto stayed = TrackOutline(TopImage(a), TopImage(still), fp, 0.0, 0.03, false);
  ASSERT_TRUE(stayed.ok()) << stayed.error;
  EXPECT_LT(CornerError(fp, stayed.value->motion, from, from), kPointToleranceM);
}

TEST(OutlineTest, TheBodysOwnMarkTellsAQuarterTurnFromNoneAndSaysWhenNoFitPutsItThere) {
  // A square outline fits a quarter turn as well as none (random-115: a
  // pinned box half hidden under a cylinder turned 88 degrees; its outline
  // fitted a 3 degree turn, 41 mm off its one mark).
  const scene::Pose2 from{0.02, 0.01, 0.1}, to{0.03, 0.0, 0.1 + M_PI / 2};
  const scene::Pose2 unturned{to.x, to.y, from.yaw};  // the same outline
  const scene::Scene a = OneBox(0.06, 0.06, 0.03, from, 1), b = OneBox(0.06, 0.06, 0.03, to, 2);
  const Polygon2 fp = BoxFootprint(a.objects[0]);
  const RangeImage before = TopImage(a), after = TopImage(b);
  auto at = [](const scene::Pose2& p) -> Eigen::Vector2d {  // 20 mm and 15 mm off the centre
    return Eigen::Vector2d(p.x, p.y) + Eigen::Rotation2Dd(p.yaw) * Eigen::Vector2d(0.02, 0.015);
  };
  // Its mark seen where each of the two puts it: that one.
  for (const scene::Pose2& end : {to, unturned}) {
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> marks;
    marks.emplace_back(at(from), at(end));
    auto m = TrackOutline(before, after, fp, 0.0, 0.03, false, {}, {}, marks);
    ASSERT_TRUE(m.ok()) << m.error;
    EXPECT_LT(CornerError(fp, m.value->motion, from, end), kPointToleranceM) << end.yaw;
  }
  // A mark where no fit of the outline puts it: the fit stands, and says by
  // how much it misses the mark.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> astray;
  astray.emplace_back(at(from), at(to) + Eigen::Vector2d(0.0, 0.03));
  auto missed = TrackOutline(before, after, fp, 0.0, 0.03, false, {}, {}, astray);
  ASSERT_TRUE(missed.ok()) << missed.error;
  ASSERT_TRUE(missed.value->mark_miss_m);
  EXPECT_GT(*missed.value->mark_miss_m, 0.02);
  EXPECT_FALSE(TrackOutline(before, after, fp, 0.0, 0.03, false).value->mark_miss_m);
}

TEST(OutlineTest, AMarkDoesNotChooseAFitThatExplainsLittleOfTheOutline) {
  // With one mark, every fit that turns about it agrees with it, however
  // little of the outline it explains (random-115 with the side view taken
  // first: a fit with 36 of its 224 points within 3 mm was taken for the one
  // mark, and put a pinned box 57 mm from its pin). A long box that stayed
  // still, fitted from a start slid most of its length along itself, keeps
  // only the stretch of its long sides that still overlaps.
  const scene::Pose2 at{0.0, 0.02, 0.0};
  const scene::Scene a = OneBox(0.10, 0.04, 0.03, at, 1), b = OneBox(0.10, 0.04, 0.03, at, 2);
  const Polygon2 fp = BoxFootprint(a.objects[0]);
  const RangeImage before = TopImage(a), after = TopImage(b);
  model::Motion2 slid;
  slid.t = Eigen::Vector2d(0.06, 0.0);
  const Eigen::Vector2d mark(at.x + 0.03, at.y + 0.01);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> astray;
  astray.emplace_back(mark, motion::Apply(slid, mark));  // a mark taken for another
  auto m = TrackOutline(before, after, fp, 0.0, 0.03, false, {}, {}, astray, {slid});
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_LT(CornerError(fp, m.value->motion, at, at), kPointToleranceM);
  ASSERT_TRUE(m.value->mark_miss_m);
  EXPECT_GT(*m.value->mark_miss_m, 0.05);
  // Where the share asked for is none, that start's fit is taken: it is there.
  OutlineOptions any;
  any.mark_fit_inlier_share = 0;
  auto taken = TrackOutline(before, after, fp, 0.0, 0.03, false, any, {}, astray, {slid});
  ASSERT_TRUE(taken.ok()) << taken.error;
  EXPECT_GT(CornerError(fp, taken.value->motion, at, at), 0.05);
}

TEST(OutlineTest, ATallerNeighbourThatStayedPutIsNotTakenForTheBodysOwnSides) {
  // random-3 under occluded marks: a low box flush against a taller one,
  // pushed 31 mm away and turned 0.36 rad. The taller box's sides stand in
  // the low box's height band, and the fit settled on them, 30 mm off. The
  // outline points on a still neighbour's footprint are not the body's.
  auto pair = [](const scene::Pose2& low, std::int64_t seed) {
    scene::Scene s = OneBox(0.0625, 0.0804, 0.0273, {-0.21, -0.15, 0.0}, seed);
    scene::SceneObject o;
    o.id = "low";
    o.shape = scene::Shape::Box(0.0285, 0.0804, 0.011);
    o.pose = low;
    o.mass = 0.1;
    s.objects.push_back(o);
    return s;
  };
  const scene::Pose2 from{-0.16447, -0.15, 0.0}, to{-0.162, -0.1815, -0.36};
  const scene::Scene a = pair(from, 6), b = pair(to, 7);
  const Polygon2 fp = BoxFootprint(a.objects[1]);
  const Polygon2 tall = BoxFootprint(a.objects[0]);
  auto m = TrackOutline(TopImage(a), TopImage(b), fp, 0.0, 0.011, false, {}, {tall});
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_LT(CornerError(fp, m.value->motion, from, to), kPointToleranceM);
  // (Without the neighbour's footprint the fit lands 33 mm off.)
}

TEST(OutlineTest, ACarrierWhoseTopIsHiddenGetsNoWrongMotion) {
  // A block under a larger disk that overhangs it on every side: no return
  // comes from its top, and the overhang hides most of its sides from the
  // top view (35 side pixels, and after the push a different part of them).
  // The fit must then fail, saying why, rather than give a wrong motion:
  // with the point threshold lowered to let it through, it is 6 mm off.
  const scene::Pose2 from{-0.15, -0.15, -1.2}, to{-0.13, -0.16, -0.9};
  const scene::Scene a = CoveredBox(from, 4), b = CoveredBox(to, 5);
  const Polygon2 fp = BoxFootprint(a.objects[0]);
  auto m = TrackOutline(TopImage(a), TopImage(b), fp, 0.0, 0.045, false);
  if (m.ok()) {
    EXPECT_LT(CornerError(fp, m.value->motion, from, to), kPointToleranceM);
  } else {
    EXPECT_NE(m.error.find("did not fit"), std::string::npos) << m.error;
  }
}

TEST(OutlineTest, ACarrierHiddenFromAboveIsFoundFromTheSide) {
  // The block of the test above, under a disk that overhangs it on every
  // side, moved at random: from the top view its outline fails, but a view
  // from the side (SideViewOf) sees two of its sides whole, and both views'
  // outlines fitted at once find it.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  int top_alone_failed = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const scene::Pose2 from{0.15 * u(rng), 0.15 * u(rng), M_PI * u(rng)};
    const scene::Pose2 to{from.x + 0.03 * u(rng), from.y + 0.03 * u(rng), from.yaw + 0.5 * u(rng)};
    const scene::Scene a = CoveredBox(from, trial + 1), b = CoveredBox(to, trial + 50);
    const Polygon2 fp = BoxFootprint(a.objects[0]);
    const Polygon2 disk = DiscFootprint({from.x, from.y, 0}, 0.03);
    const auto view = observe::SideViewOf({fp, 0.0, 0.045}, {{disk, 0.045, 0.105}});
    ASSERT_TRUE(view.has_value());
    auto capture = [&](const scene::Scene& s) {
      const world::Snapshot w = world::SnapshotAtRest(s);
      devices::EmulatedRangeSensor sensor([&] { return w; }, s.devices.range_sensor, s.Seed());
      auto r = sensor.Capture(*view);
      EXPECT_TRUE(r.ok()) << r.error;
      return r.ok() ? *r.value : RangeImage{};
    };
    const RangeImage top_a = TopImage(a), top_b = TopImage(b);
    const RangeImage side_a = capture(a), side_b = capture(b);
    top_alone_failed += !TrackOutline(top_a, top_b, fp, 0.0, 0.045, false).ok();
    auto m = TrackOutline({{&top_a, &top_b}, {&side_a, &side_b}}, fp, 0.0, 0.045, false);
    ASSERT_TRUE(m.ok()) << "trial " << trial << ": " << m.error;
    const double e = CornerError(fp, m.value->motion, from, to);
    worst = std::max(worst, e);
    EXPECT_LT(e, kPointToleranceM) << "trial " << trial;
  }
  EXPECT_GE(top_alone_failed, 6);
  std::printf("covered_carrier_side_view_corner_error_mm_max=%.3f top_view_alone_failed=%d/12\n",
              worst * 1e3, top_alone_failed);
}

TEST(OutlineTest, TheSideViewLooksPastATallNeighbourAndStaysWithinReach) {
  // A box with a taller box flush against its +x side: of its four corners,
  // the view comes from one on the -x side, and sees the box's centre.
  const Polygon2 box{{-0.02, -0.02}, {0.02, -0.02}, {0.02, 0.02}, {-0.02, 0.02}};
  const Polygon2 wall{{0.021, -0.06}, {0.06, -0.06}, {0.06, 0.06}, {0.021, 0.06}};
  const auto view = observe::SideViewOf({box, 0.0, 0.03}, {{wall, 0.0, 0.12}});
  ASSERT_TRUE(view.has_value());
  const Eigen::Vector3d eye = view->translation();
  EXPECT_LT(eye.x(), 0.0);
  EXPECT_GT(eye.z(), 0.1);
  const Eigen::Vector3d axis = view->linear().col(2);  // the optical axis
  const Eigen::Vector3d to_centre = (Eigen::Vector3d(0, 0, 0.015) - eye).normalized();
  EXPECT_GT(axis.dot(to_centre), 0.9999);
  // Beyond the arm's reach, no view.
  const Polygon2 far{{1.6, 0}, {1.64, 0}, {1.64, 0.04}, {1.6, 0.04}};
  EXPECT_FALSE(observe::SideViewOf({far, 0.0, 0.03}, {}).has_value());
}

TEST(OutlineTest, ARoundBodyGivesItsShiftButNoTurnAndNothingThereIsAnError) {
  auto disk = [](const scene::Pose2& p, std::int64_t seed) { return OneDisc(0.04, 0.03, p, seed); };
  const scene::Pose2 from{0.05, -0.05, 0.0}, to{0.08, -0.04, 0.7};
  const Polygon2 fp = DiscFootprint(from, 0.04);
  auto m =
      TrackOutline(TopImage(disk(from, 1)), TopImage(disk(to, 2)), fp, 0.0, 0.03, /*round=*/true);
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_FALSE(m.value->angle_known);
  EXPECT_DOUBLE_EQ(m.value->motion.theta, 0.0);
  EXPECT_LT((m.value->motion.t - Eigen::Vector2d(0.03, 0.01)).norm(), kPointToleranceM);

  // Where the model thinks a body stands 5 to 8 cm up, there is nothing.
  auto none = TrackOutline(TopImage(disk(from, 1)), TopImage(disk(to, 2)), fp, 0.05, 0.08, true);
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.error.find("range pixels"), std::string::npos) << none.error;
}

TEST(OutlineTest, AFitStartedWhereTheChildWentFindsTheDiscAndAWrongStartChangesNothing) {
  // random-88: a box fixed on a free disc it covers but for a rim, pushed
  // with a moment, turned both 40 degrees; the disc's rim went 14 mm. In the
  // scene the fits from no motion and from the outlines' shift did not fit
  // (17 of 93 pixels within 3 mm); the child's motion is a start as well. A
  // start is only a start: one 20 mm off, or none at all, finds the same.
  auto stack = [](const scene::Pose2& p, std::int64_t seed) {
    scene::Scene s = OneDisc(0.0302, 0.026, p, seed);
    scene::SceneObject box;
    box.id = "box";
    box.on = "disc";
    box.shape = scene::Shape::Box(0.0498, 0.0546, 0.0146);
    const Eigen::Vector2d off = Eigen::Rotation2Dd(p.yaw) * Eigen::Vector2d(0.008, 0.0);
    box.pose = {p.x + off.x(), p.y + off.y(), p.yaw + 0.18};
    box.mass = 0.064;
    s.objects.push_back(box);
    return s;
  };
  const scene::Pose2 from{-0.230, 0.151, -2.89}, to{-0.2443, 0.1553, -2.89 - 0.71};
  model::Motion2 truth;
  truth.theta = to.yaw - from.yaw;
  truth.t = Eigen::Vector2d(to.x, to.y) -
            Eigen::Rotation2Dd(truth.theta) * Eigen::Vector2d(from.x, from.y);
  model::Motion2 astray = truth;
  astray.t += Eigen::Vector2d(0.02, 0.0);
  const Polygon2 fp = DiscFootprint(from, 0.0302);
  const RangeImage before = TopImage(stack(from, 1)), after = TopImage(stack(to, 2));
  const Eigen::Vector2d shift(to.x - from.x, to.y - from.y);
  for (const auto& starts : {std::vector<model::Motion2>{}, std::vector<model::Motion2>{truth},
                             std::vector<model::Motion2>{astray}}) {
    auto m = TrackOutline(before, after, fp, 0.0, 0.026, /*round=*/true, {}, {}, {}, starts);
    ASSERT_TRUE(m.ok()) << m.error;
    EXPECT_DOUBLE_EQ(m.value->motion.theta, 0.0);  // round: its centre's shift only
    EXPECT_LT((m.value->motion.t - shift).norm(), kPointToleranceM) << starts.size();
  }
}

// A stack the scan took for one object, after a push moved its top layer:
// where the object was and no longer is, the top range image shows the lower
// layer's top, not the floor. One box as tall as the two, moved as far,
// leaves only floor there; and a neighbour standing where it was is the
// neighbour's, not a layer.
TEST(LeftBehindTest, ATopLayerPushedOffUncoversTheLayerUnderIt) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  const learn::LeftBehindOptions o;
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const double sx = 0.045 + 0.02 * std::abs(u(rng)), sy = 0.04 + 0.02 * std::abs(u(rng));
    const double low = 0.015 + 0.035 * std::abs(u(rng)), high = 0.02 + 0.03 * std::abs(u(rng));
    const scene::Pose2 at{0.15 * u(rng), 0.1 * u(rng), M_PI * u(rng)};
    // Pushed 12 to 20 mm along a random direction, turned up to 0.2 rad.
    const double way = M_PI * u(rng), far = 0.012 + 0.008 * std::abs(u(rng));
    const scene::Pose2 to{at.x + far * std::cos(way), at.y + far * std::sin(way),
                          at.yaw + 0.2 * u(rng)};
    scene::Scene stack = OneBox(sx, sy, low, at, trial + 1);
    scene::SceneObject top;
    top.id = "top";
    top.on = "box";
    top.shape = scene::Shape::Box(sx, sy, high);
    top.pose = to;
    top.mass = 0.1;
    stack.objects.push_back(top);
    const Polygon2 was = BoxFootprint(stack.objects[0]), now = BoxFootprint(top);
    const auto left = learn::FindLeftBehind(TopImage(stack), was, now, 0.0, low + high, {}, o);
    ASSERT_TRUE(left) << "trial " << trial;
    worst = std::max(worst, std::abs(left->top_m - low));
    EXPECT_NEAR(left->top_m, low, 0.0015) << "trial " << trial;
    EXPECT_GE(left->returns, o.min_returns);

    scene::Scene whole = OneBox(sx, sy, low + high, to, trial + 50);
    EXPECT_FALSE(learn::FindLeftBehind(TopImage(whole), was, now, 0.0, low + high, {}, o))
        << "trial " << trial;
    EXPECT_FALSE(learn::FindLeftBehind(TopImage(stack), was, now, 0.0, low + high, {{was, low}}, o))
        << "trial " << trial;
  }
  std::printf("left_behind_height_error_mm_max=%.3f\n", worst * 1e3);
}

// random-21: a taller box's carved footprint took in 10 mm of the lower box
// beside it, whose own footprint fell 7 mm short. Pushed away, the taller box
// uncovered the lower one's side, seen aslant from the top view: a band of
// returns at many heights, most near its top. They are the neighbour's.
TEST(LeftBehindTest, ANeighboursSideSeenPastItsShortFootprintIsNotALayer) {
  const double x0 = -0.17;  // left of the sensor, which sees the +x sides
  scene::Scene s = OneBox(0.05, 0.05, 0.048, {x0 + 0.040, 0, 0}, 3);
  scene::SceneObject low;
  low.id = "low";
  low.shape = scene::Shape::Box(0.03, 0.05, 0.031);
  low.pose = {x0 - 0.015, 0, 0};
  low.mass = 0.2;
  s.objects.push_back(low);
  auto rect = [](double x_lo, double x_hi) {
    return Polygon2{{x_lo, -0.025}, {x_hi, -0.025}, {x_hi, 0.025}, {x_lo, 0.025}};
  };
  const Polygon2 was = rect(x0 - 0.010, x0 + 0.050);  // at the scan, before a 15 mm push
  const Polygon2 now = rect(x0 + 0.015, x0 + 0.065);
  const learn::Neighbour short_of_it{rect(x0 - 0.030, x0 - 0.007), 0.031};
  const RangeImage after = TopImage(s);
  learn::LeftBehindOptions o;
  EXPECT_FALSE(learn::FindLeftBehind(after, was, now, 0.0, 0.048, {short_of_it}, o));
  o.neighbour_top_m = 0;
  EXPECT_TRUE(learn::FindLeftBehind(after, was, now, 0.0, 0.048, {short_of_it}, o))
      << "the side is not in view: the case is not made";
}

// random-99: a box flush beside a low slab, whose lower part the scan gave
// to the slab (one footprint for both up to the slab's top), with the box's
// upper part on it. Pushed 20 mm away, the box leaves the floor in view where
// it was, not the slab's top. A box that truly stands on a wider slab leaves
// the slab's top.
TEST(LeftBehindTest, ABoxBesideASlabLeavesTheFloorWhereTheSlabSeemedToReach) {
  const double slab_h = 0.017, box_h = 0.032;
  for (const double x0 : {-0.17, 0.12}) {  // either side of the sensor
    auto rect = [](double x_lo, double x_hi) {
      return Polygon2{{x_lo, -0.044}, {x_hi, -0.044}, {x_hi, 0.044}, {x_lo, 0.044}};
    };
    const Polygon2 was = rect(x0 + 0.037, x0 + 0.073);   // the box at the scan
    const Polygon2 now = rect(x0 + 0.057, x0 + 0.093);   // 20 mm on
    const Polygon2 scanned_slab = rect(x0, x0 + 0.073);  // the slab and the box's lower part
    scene::Scene beside = OneBox(0.073 - 0.036, 0.088, slab_h, {x0 + 0.0185, 0, 0}, 5);
    scene::SceneObject box;
    box.id = "beside";
    box.shape = scene::Shape::Box(0.036, 0.088, box_h);
    box.pose = {x0 + 0.075, 0, 0};
    box.mass = 0.2;
    beside.objects.push_back(box);
    const learn::LeftBehindOptions o;
    const auto floor =
        learn::LookUnderChild(TopImage(beside), was, now, scanned_slab, slab_h, {}, o);
    EXPECT_GE(floor.below, o.min_returns) << x0;
    EXPECT_LT(floor.on_top, floor.below / 10) << x0;

    scene::Scene on = OneBox(0.073, 0.088, slab_h, {x0 + 0.0365, 0, 0}, 6);
    box.id = "on";
    box.on = "box";
    box.shape = scene::Shape::Box(0.036, 0.088, box_h - slab_h);
    on.objects.push_back(box);
    const auto top = learn::LookUnderChild(TopImage(on), was, now, scanned_slab, slab_h, {}, o);
    EXPECT_GE(top.on_top, o.min_returns) << x0;
    EXPECT_LT(top.below, top.on_top / 10) << x0;
  }
}

}  // namespace
}  // namespace hv::track
