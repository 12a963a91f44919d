// The emulated tabletop physics against what real objects do when pushed.
// Scenes are the reference experiments; tolerances are named after their cause.
#include "devices/physics/tabletop_physics.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "devices/scene/scene_json.h"

namespace hv::physics {
namespace {

constexpr double kPushM = 0.02;   // the scenes' push_distance_m
constexpr double kStillM = 1e-4;  // "does not move": well under a 5 mm mark
constexpr double kStillRad = 1e-3;
constexpr double kFingerSlackM = 0.001;        // finger penetration and contact onset
constexpr double kStopComplianceM = 0.0015;    // 19.6 N on a 2e4 N/m stop, plus contact onset
constexpr double kQuasiStaticForceTol = 0.10;  // regularised friction and finger damping

scene::Scene Load(const std::string& name) {
  const std::string path = std::string(HV_SHARED_DIR) + "/scenes/" + name;
  if (!std::filesystem::exists(path)) return {};
  return scene::LoadSceneFile(path);
}

#define LOAD_OR_SKIP(var, name)        \
  const scene::Scene var = Load(name); \
  if (var.objects.empty()) GTEST_SKIP() << "no " name;

PushOutcome PushOk(TabletopPhysics& physics, Eigen::Vector3d start, Eigen::Vector2d dir,
                   double travel = kPushM) {
  PushCommand c;
  c.start = start;
  c.direction = dir;
  c.travel_after_contact_m = travel;
  auto r = physics.Push(c);
  EXPECT_TRUE(r.ok()) << r.error;
  return r.ok() ? *r.value : PushOutcome{};
}

const ObjectMotion& Of(const PushOutcome& o, const std::string& id) {
  for (const auto& m : o.motions)
    if (m.id == id) return m;
  static const ObjectMotion none;
  ADD_FAILURE() << "no motion for " << id;
  return none;
}

TEST(PhysicsTest, PushThroughTheCentreOnlySlides) {
  LOAD_OR_SKIP(s, "single-block.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.0, 0.02}, {1, 0});
  const auto& m = Of(out, "block");
  EXPECT_FALSE(out.blocked);
  EXPECT_NEAR(m.theta, 0.0, kStillRad);
  EXPECT_NEAR(m.t.x(), kPushM, kFingerSlackM);
  EXPECT_NEAR(m.t.y(), 0.0, kStillM);
}

TEST(PhysicsTest, OffCentrePushTurnsAndSlides) {
  LOAD_OR_SKIP(s, "single-block.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.025, 0.02}, {1, 0});
  const auto& m = Of(out, "block");
  // Pushing +x on the +y side turns the block clockwise (negative theta).
  EXPECT_LT(m.theta, -0.05);
  EXPECT_GT(m.t.norm(), 0.01);
}

TEST(PhysicsTest, QuasiStaticPushNeedsAboutMuMg) {
  LOAD_OR_SKIP(s, "single-block.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.0, 0.02}, {1, 0});
  // Steady sliding: skip the first 5 mm (impact) and the end (finger halts).
  std::vector<double> f;
  const double x_contact = -0.06 - TabletopPhysics::kFingerRadiusM;
  for (const auto& sm : out.samples) {
    const double travel = sm.finger.x() - x_contact;
    if (travel > 0.005 && travel < 0.018) f.push_back(sm.force_n);
  }
  ASSERT_GT(f.size(), 100u);
  std::nth_element(f.begin(), f.begin() + f.size() / 2, f.end());
  const double mu_m_g = 0.4 * 0.25 * TabletopPhysics::kGravity;
  EXPECT_NEAR(f[f.size() / 2], mu_m_g, kQuasiStaticForceTol * mu_m_g);
}

TEST(PhysicsTest, RailObjectDoesNotMoveAcrossItsRail) {
  LOAD_OR_SKIP(s, "rail-block.json");
  TabletopPhysics physics(s);
  // The rail runs along (cos 30, sin 30); push along the perpendicular.
  const auto out = PushOk(physics, {0.05, -0.0866, 0.035}, {-0.5, 0.866});
  EXPECT_TRUE(out.blocked);
  EXPECT_GE(out.peak_force_n, s.devices.manipulator.max_force_n);
  EXPECT_LT(Of(out, "slider").t.norm(), kStillM);
  EXPECT_NEAR(Of(out, "slider").theta, 0.0, kStillRad);
}

TEST(PhysicsTest, RailObjectMovesOnlyAlongItsRail) {
  LOAD_OR_SKIP(s, "rail-block.json");
  TabletopPhysics physics(s);
  const Eigen::Vector2d rail(0.8660254037844387, 0.5);
  // Slightly off the rail line, so that a free object would turn and drift.
  const auto out = PushOk(physics, {-0.0866 - 0.01, -0.05 + 0.017, 0.035}, rail);
  const auto& m = Of(out, "slider");
  EXPECT_FALSE(out.blocked);
  EXPECT_NEAR(m.theta, 0.0, 1e-9);
  EXPECT_NEAR(m.t.dot(rail), kPushM, kFingerSlackM);
  EXPECT_NEAR(m.t.dot(Eigen::Vector2d(-rail.y(), rail.x())), 0.0, 1e-9);
}

TEST(PhysicsTest, CupOnItsAxisTurnsWithoutSlidingOnTheSaucer) {
  LOAD_OR_SKIP(s, "cup-and-saucer.json");
  TabletopPhysics physics(s);
  const auto before = physics.Snapshot();
  // A finger sweeping past the cup's rim at 0.03 m from its axis.
  const auto out = PushOk(physics, {0.03, -0.1, 0.05}, {0, 1});
  const auto after = physics.Snapshot();
  const auto& cup = Of(out, "cup");
  const auto& saucer = Of(out, "saucer");
  EXPECT_GT(std::abs(cup.theta - saucer.theta), 0.05) << "the cup turns relative to the saucer";
  // The cup's centre, seen from the saucer, has not moved.
  const Eigen::Isometry3d rel_before =
      before.solids[0].world_T_body.inverse() * before.solids[1].world_T_body;
  const Eigen::Isometry3d rel_after =
      after.solids[0].world_T_body.inverse() * after.solids[1].world_T_body;
  EXPECT_LT((rel_after.translation() - rel_before.translation()).norm(), kStillM);
}

TEST(PhysicsTest, SlippingFingerCannotTurnTheCup) {
  LOAD_OR_SKIP(s, "cup-and-saucer.json");
  TabletopPhysics gripping(s), slipping(s);
  slipping.set_faults({true});
  const auto a = PushOk(gripping, {0.03, -0.1, 0.05}, {0, 1});
  const auto b = PushOk(slipping, {0.03, -0.1, 0.05}, {0, 1});
  const double turn_a = std::abs(Of(a, "cup").theta - Of(a, "saucer").theta);
  const double turn_b = std::abs(Of(b, "cup").theta - Of(b, "saucer").theta);
  EXPECT_LT(turn_b, 0.5 * turn_a);
}

TEST(PhysicsTest, GluedBlocksMoveAsOne) {
  LOAD_OR_SKIP(s, "glued-blocks.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.01, 0.06}, {1, 0});
  const auto& base = Of(out, "base");
  const auto& top = Of(out, "top");
  EXPECT_GT(base.t.norm(), 0.01);
  EXPECT_NEAR(base.theta, top.theta, 1e-12);
  EXPECT_LT((base.t - top.t).norm(), 1e-12);
}

TEST(PhysicsTest, PushedBlockMovesItsNeighbour) {
  LOAD_OR_SKIP(s, "two-blocks.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.0, 0.02}, {1, 0});
  EXPECT_NEAR(Of(out, "left").t.x(), kPushM, kFingerSlackM);
  EXPECT_NEAR(Of(out, "right").t.x(), kPushM, kFingerSlackM);
}

TEST(PhysicsTest, StackedObjectRidesOnItsCarrier) {
  LOAD_OR_SKIP(s, "stacked-blocks.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.0, 0.02}, {1, 0});
  EXPECT_NEAR(Of(out, "bottom").t.x(), kPushM, kFingerSlackM);
  EXPECT_LT((Of(out, "upper").t - Of(out, "bottom").t).norm(), kFingerSlackM);
}

TEST(PhysicsTest, BoundedObjectStopsAtItsLimitThenTheForceLimitStopsTheFinger) {
  LOAD_OR_SKIP(s, "tray-block.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.0, 0.03}, {1, 0}, 0.04);
  EXPECT_TRUE(out.blocked);
  EXPECT_LT(out.travel_after_contact_m, 0.04);
  EXPECT_NEAR(Of(out, "block").t.x(), 0.015, kStopComplianceM);
  EXPECT_LT(Of(out, "tray").t.norm(), 1e-12);
}

// The scene format gives bounded limits along the world's axes, whatever the
// carrier's yaw. Turned by 45 degrees, carrier axes would let the block go
// to its corner at 21 mm along the push.
TEST(PhysicsTest, BoundedLimitsAreWorldAxesOnATurnedCarrier) {
  LOAD_OR_SKIP(tray_block, "tray-block.json");
  scene::Scene s = tray_block;
  for (auto& o : s.objects)
    if (o.id == "tray") o.pose.yaw = M_PI / 4;
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.0, 0.03}, {1, 0}, 0.04);
  EXPECT_TRUE(out.blocked);
  EXPECT_NEAR(Of(out, "block").t.x(), 0.015, kStopComplianceM);
  EXPECT_NEAR(Of(out, "block").t.y(), 0.0, kStopComplianceM);
}

TEST(PhysicsTest, PushingAFixedObjectIsBlocked) {
  LOAD_OR_SKIP(s, "desk.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.3, 0.05, 0.01}, {1, 0});
  EXPECT_TRUE(out.blocked);
  EXPECT_LT(out.travel_after_contact_m, kFingerSlackM);
  for (const auto& m : out.motions) EXPECT_LT(m.t.norm(), kStillM) << m.id;
}

TEST(PhysicsTest, SnapshotFollowsThePush) {
  LOAD_OR_SKIP(s, "single-block.json");
  TabletopPhysics physics(s);
  const auto out = PushOk(physics, {-0.1, 0.0, 0.02}, {1, 0});
  EXPECT_NEAR(physics.Snapshot().solids[0].world_T_body.translation().x(), Of(out, "block").t.x(),
              1e-12);
  // A second push continues from there.
  const auto again = PushOk(physics, {-0.1, 0.0, 0.02}, {1, 0});
  EXPECT_NEAR(physics.Snapshot().solids[0].world_T_body.translation().x(), 2 * kPushM,
              2 * kFingerSlackM);
  EXPECT_GT(again.approach_m, out.approach_m);
}

TEST(PhysicsTest, FramesArriveDuringThePush) {
  LOAD_OR_SKIP(s, "single-block.json");
  TabletopPhysics physics(s);
  std::vector<double> xs;
  PushCommand c;
  c.start = {-0.1, 0.0, 0.02};
  const auto r =
      physics.Push(c, 0.05, [&](double, const world::Snapshot& w, const Eigen::Vector3d&) {
        xs.push_back(w.solids[0].world_T_body.translation().x());
      });
  ASSERT_TRUE(r.ok());
  EXPECT_GT(xs.size(), 10u);
  EXPECT_TRUE(std::is_sorted(xs.begin(), xs.end()));
  EXPECT_GT(xs.back() - xs.front(), 0.015);
}

TEST(PhysicsTest, SamePushReplaysIdentically) {
  LOAD_OR_SKIP(s, "desk.json");
  TabletopPhysics a(s), b(s);
  const auto oa = PushOk(a, {-0.1, -0.01, 0.032}, {1, 0});
  const auto ob = PushOk(b, {-0.1, -0.01, 0.032}, {1, 0});
  ASSERT_EQ(oa.motions.size(), ob.motions.size());
  for (std::size_t i = 0; i < oa.motions.size(); ++i) {
    EXPECT_EQ(oa.motions[i].theta, ob.motions[i].theta);
    EXPECT_EQ(oa.motions[i].t, ob.motions[i].t);
  }
  EXPECT_EQ(oa.peak_force_n, ob.peak_force_n);
}

TEST(PhysicsTest, BadPushesAreResultsWithReasons) {
  LOAD_OR_SKIP(s, "single-block.json");
  TabletopPhysics physics(s);
  PushCommand inside;
  inside.start = {0.0, 0.0, 0.02};
  const std::string in_block = physics.Push(inside).error;
  EXPECT_NE(in_block.find("(0.000, 0.000, 0.020) lies inside or against an object"),
            std::string::npos)
      << in_block;
  // A real arm's collision check knows no names; the scene's ids stay out.
  EXPECT_EQ(in_block.find("block"), std::string::npos) << in_block;
  PushCommand nan;
  nan.start = {-0.1, 0, 0.02};
  nan.direction = {std::nan(""), 0};
  EXPECT_NE(physics.Push(nan).error.find("direction"), std::string::npos);
  PushCommand miss;
  miss.start = {-0.1, 0.2, 0.02};
  EXPECT_NE(physics.Push(miss).error.find("touched nothing"), std::string::npos);
  PushCommand above;
  above.start = {-0.1, 0.0, 0.1};  // over the block's top
  EXPECT_FALSE(physics.Push(above).ok());
  EXPECT_LT(physics.Snapshot().solids[0].world_T_body.translation().norm(), 1e-12)
      << "nothing moved";
}

}  // namespace
}  // namespace hv::physics
