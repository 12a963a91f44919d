// The virtual space on models explored from the reference scenes (the
// emulators, the scan and the pushes, as the daemon would run them): a hand
// handles each kind of object and must feel what the real one would do.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "clients/sim/haptic_loop.h"
#include "clients/sim/haptic_script.h"
#include "clients/sim/virtual_space.h"
#include "devices/scene/scene_json.h"
#include "solver/core/format_error.h"
#include "tests/support/reference_models.h"

namespace hv {
namespace {

namespace fs = std::filesystem;

scene::Scene Reference(const std::string& name) { return testing::ReferenceScene(name); }
const model::Model& Explored(const std::string& name) { return testing::ExploredReference(name); }

const model::Arc* ArcOfType(const model::Model& m, ConstraintType type) {
  for (const auto& a : m.arcs)
    if (a.kind == model::ArcKind::kSupport && a.constraint.type == type) return &a;
  return nullptr;
}

const model::Node& NodeOf(const model::Model& m, const std::string& id) {
  const model::Node* n = m.FindNode(id);
  EXPECT_NE(n, nullptr) << id;
  return *n;
}

// Grasp height: halfway up the node (a drag by the top would also tip it).
Eigen::Vector3d MidPoint(const model::Model& m, const model::Node& n) {
  const model::Arc* a = m.SupportOf(n.id);
  const double base = a && a->contact_height ? *a->contact_height : n.bbox_min.z();
  return {n.centroid.x(), n.centroid.y(), 0.5 * (base + n.top_height)};
}

sim::HapticScript Drag(const Eigen::Vector3d& from, const Eigen::Vector3d& by, double seconds) {
  sim::HapticScript s;
  s.grasp_at = from;
  s.path = {{0.0, from}, {0.2, from}, {0.2 + seconds, from + by}};
  return s;
}

struct Handled {
  std::vector<sim::BodyPose> start, end;
  std::vector<Eigen::Vector3d> forces;  // coupling force on the object, every step
  double peak_n = 0.0;
  std::optional<std::string> grasped;
  const sim::BodyPose& End(const std::string& id) const {
    for (const auto& p : end)
      if (p.id == id) return p;
    throw std::runtime_error("no pose of " + id);
  }
  const sim::BodyPose& Start(const std::string& id) const {
    for (const auto& p : start)
      if (p.id == id) return p;
    throw std::runtime_error("no pose of " + id);
  }
};

Handled Handle(const model::Model& m, const sim::HapticScript& script, double extra_s = 0.3) {
  sim::VirtualSpace space(m);
  sim::ScriptedHand hand(script);
  Handled r;
  r.start = space.Poses();
  r.grasped = space.Grasp(script.grasp_at, {script.stiffness_n_m, script.damping_ns_m});
  sim::LoopOptions o;
  o.duration_s = script.end_s() + extra_s;
  sim::RunLoop(o, [&](std::int64_t, double t) {
    const Eigen::Vector3d f = space.Step(hand.Position(t), hand.Velocity(t));
    hand.Render(-f);
    r.forces.push_back(f);
    return true;
  });
  r.end = space.Poses();
  r.peak_n = hand.peak_force_n();
  return r;
}

TEST(VirtualSpaceTest, ARailObjectResistsAcrossItsRailAndFollowsAlongIt) {
  const model::Model& m = Explored("rail-block");
  const model::Arc* rail = ArcOfType(m, ConstraintType::kRail);
  ASSERT_NE(rail, nullptr);
  const Eigen::Vector2d d = rail->constraint.direction;
  const Eigen::Vector2d across(-d.y(), d.x());
  const model::Node& n = NodeOf(m, rail->child);
  const Eigen::Vector3d at = MidPoint(m, n);

  const Handled cross = Handle(m, Drag(at, 0.03 * Eigen::Vector3d(across.x(), across.y(), 0), 1.0));
  ASSERT_EQ(cross.grasped, rail->child);
  const auto& s = cross.Start(n.id);
  const auto& e = cross.End(n.id);
  const Eigen::Vector2d moved(e.x - s.x, e.y - s.y);
  EXPECT_LT(std::abs(moved.dot(across)), 0.001) << "moved across the rail";
  // The hand is 3 cm off: the spring (500 N/m) says so.
  EXPECT_GT(cross.peak_n, 10.0);

  // Along the rail, within what was observed of it: it follows.
  ASSERT_TRUE(rail->constraint.rail_limits.has_value());
  const Interval seen = *rail->constraint.rail_limits;
  const double along = 0.8 * (std::abs(seen.hi) > std::abs(seen.lo) ? seen.hi : seen.lo);
  ASSERT_GT(std::abs(along), 0.003);
  const Handled with = Handle(m, Drag(at, along * Eigen::Vector3d(d.x(), d.y(), 0), 1.0));
  const auto& e2 = with.End(n.id);
  const Eigen::Vector2d moved2(e2.x - s.x, e2.y - s.y);
  EXPECT_NEAR(moved2.dot(d), along, 0.002);
  EXPECT_LT(std::abs(moved2.dot(across)), 1e-4);
  EXPECT_LT(with.peak_n, 0.5 * cross.peak_n);
}

TEST(VirtualSpaceTest, AnAxisObjectOnlyTurnsAboutItsCentre) {
  const model::Model& m = Explored("cup-and-saucer");
  const model::Arc* axis = ArcOfType(m, ConstraintType::kAxis);
  ASSERT_NE(axis, nullptr);
  const model::Node& cup = NodeOf(m, axis->child);
  const Eigen::Vector2d c = axis->constraint.center;
  // Grasp 2 cm from the centre and pull tangentially.
  const Eigen::Vector2d r = (cup.centroid.head<2>() - c).norm() > 0.01
                                ? Eigen::Vector2d((cup.centroid.head<2>() - c).normalized())
                                : Eigen::Vector2d(1, 0);
  Eigen::Vector3d at = MidPoint(m, cup);
  at.head<2>() = c + 0.02 * r;
  const Eigen::Vector3d pull(-r.y() * 0.015, r.x() * 0.015, 0.0);
  const Handled run = Handle(m, Drag(at, pull, 1.0));
  ASSERT_EQ(run.grasped, cup.id);
  const auto& s = run.Start(cup.id);
  const auto& e = run.End(cup.id);
  const auto& ps = run.Start(axis->parent);
  const auto& pe = run.End(axis->parent);
  // The cup turned relative to its saucer...
  const double turned = (e.yaw - pe.yaw) - (s.yaw - ps.yaw);
  EXPECT_GT(std::abs(turned), 0.2);
  // ...about the axis: its centroid kept its distance from the centre, carried by the saucer.
  const Eigen::Rotation2Dd saucer_turn(pe.yaw - ps.yaw);
  const Eigen::Vector2d centre_now =
      Eigen::Vector2d(pe.x, pe.y) + saucer_turn * (c - Eigen::Vector2d(ps.x, ps.y));
  const double r0 = (Eigen::Vector2d(s.x, s.y) - c).norm();
  const double r1 = (Eigen::Vector2d(e.x, e.y) - centre_now).norm();
  EXPECT_NEAR(r1, r0, 1e-4);
}

TEST(VirtualSpaceTest, WeldedObjectsStayTogether) {
  const model::Model& m = Explored("glued-blocks");
  const model::Arc* weld = ArcOfType(m, ConstraintType::kFixed);
  ASSERT_NE(weld, nullptr);
  ASSERT_NE(weld->parent, model::kFloorId);
  const model::Node& base = NodeOf(m, weld->parent);
  const Handled run = Handle(m, Drag(MidPoint(m, base), {0.06, 0.02, 0.0}, 1.5));
  ASSERT_EQ(run.grasped, base.id);
  const auto &bs = run.Start(base.id), &be = run.End(base.id);
  const auto &ts = run.Start(weld->child), &te = run.End(weld->child);
  EXPECT_GT(std::hypot(be.x - bs.x, be.y - bs.y), 0.05) << "the base was dragged";
  // The top's pose relative to the base did not change.
  const Eigen::Vector2d rel_s =
      Eigen::Rotation2Dd(-bs.yaw) * Eigen::Vector2d(ts.x - bs.x, ts.y - bs.y);
  const Eigen::Vector2d rel_e =
      Eigen::Rotation2Dd(-be.yaw) * Eigen::Vector2d(te.x - be.x, te.y - be.y);
  EXPECT_LT((rel_e - rel_s).norm(), 1e-6);
  EXPECT_NEAR(te.yaw - be.yaw, ts.yaw - bs.yaw, 1e-9);
  EXPECT_NEAR(te.z - be.z, ts.z - bs.z, 1e-6);
}

TEST(VirtualSpaceTest, AFreeBlockFollowsWithADragNearMuMG) {
  const scene::Scene truth = Reference("single-block");
  const double mu_m_g = truth.FrictionOf(0) * truth.objects[0].mass * 9.81;
  const model::Model& m = Explored("single-block");
  const model::Arc* free = ArcOfType(m, ConstraintType::kFree);
  ASSERT_NE(free, nullptr);
  ASSERT_TRUE(free->constraint.friction_weight_n.has_value());
  const model::Node& n = NodeOf(m, free->child);
  // 10 cm in 2 s (5 cm/s): the horizontal force over the middle second.
  const Handled run = Handle(m, Drag(MidPoint(m, n), {0.10, 0.0, 0.0}, 2.0));
  ASSERT_EQ(run.grasped, n.id);
  double sum = 0;
  int count = 0;
  for (std::size_t k = 700; k < 1700; ++k, ++count) sum += run.forces[k].head<2>().norm();
  const double drag = sum / count;
  const auto &s = run.Start(n.id), &e = run.End(n.id);
  EXPECT_NEAR(e.x - s.x, 0.10, 0.01) << "it follows the hand";
  // What the model measured, and what the scene's truth says, within the
  // model's own friction estimate error (hveval: 0.81 to 1.57 of the truth).
  EXPECT_NEAR(drag, *free->constraint.friction_weight_n,
              0.05 * *free->constraint.friction_weight_n);
  EXPECT_NEAR(drag, mu_m_g, 0.2 * mu_m_g) << "truth mu m g = " << mu_m_g;
  std::printf("free block: drag %.3f N, model friction x weight %.3f N, truth mu m g %.3f N\n",
              drag, *free->constraint.friction_weight_n, mu_m_g);
}

TEST(VirtualSpaceTest, AFreeLeafCanBeLiftedOffWhatCarriesIt) {
  const model::Model& m = Explored("stacked-blocks");
  const model::Arc* on_block = nullptr;
  for (const auto& a : m.arcs)
    if (a.kind == model::ArcKind::kSupport && a.parent != model::kFloorId) on_block = &a;
  ASSERT_NE(on_block, nullptr);
  const model::Node& upper = NodeOf(m, on_block->child);
  const Handled run = Handle(m, Drag(MidPoint(m, upper), {0.0, 0.0, 0.05}, 1.0));
  ASSERT_EQ(run.grasped, upper.id);
  const auto &us = run.Start(upper.id), &ue = run.End(upper.id);
  const auto &bs = run.Start(on_block->parent), &be = run.End(on_block->parent);
  EXPECT_NEAR(ue.z - us.z, 0.05, 0.005) << "lifted";
  EXPECT_LT(std::hypot(be.x - bs.x, be.y - bs.y), 0.001) << "what carried it stays";
  // A carrier (something stands on it) slides but is not lifted.
  const model::Node& lower = NodeOf(m, on_block->parent);
  const Handled pull = Handle(m, Drag(MidPoint(m, lower), {0.0, 0.0, 0.03}, 1.0));
  EXPECT_NEAR(pull.End(lower.id).z, pull.Start(lower.id).z, 1e-6);
  EXPECT_GT(pull.peak_n, 10.0) << "the hand feels that it cannot lift it";
}

TEST(VirtualSpaceTest, ABoundedObjectStopsAtItsLimits) {
  const model::Model& m = Explored("tray-block");
  const model::Arc* bounded = ArcOfType(m, ConstraintType::kBounded);
  ASSERT_NE(bounded, nullptr);
  const model::Node& n = NodeOf(m, bounded->child);
  const double hi = bounded->constraint.limits_x.hi;
  const Handled run = Handle(m, Drag(MidPoint(m, n), {hi + 0.05, 0.0, 0.0}, 1.5));
  const double moved = run.End(n.id).x - run.Start(n.id).x;
  EXPECT_LT(moved, hi + 0.003) << "beyond the limit";
  EXPECT_GT(moved, hi - 0.003) << "short of the limit";
}

TEST(VirtualSpaceTest, ModelsThatCannotBeSimulatedAreRefusedNamingTheNode) {
  model::Model m = Explored("single-block");
  for (auto it = m.arcs.begin(); it != m.arcs.end(); ++it)
    if (it->kind == model::ArcKind::kSupport) {
      m.arcs.erase(it);
      break;
    }
  try {
    sim::VirtualSpace space(m);
    FAIL() << "accepted a node without support";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(": no support arc"), std::string::npos) << e.what();
  }
}

TEST(HapticScriptTest, InterpolatesAndRejectsBadScriptsNamingThePath) {
  const auto s = sim::ParseHapticScript(
      R"({"format": "hv-haptic/1", "grasp_at": [0, 0, 0.02],
          "path": [[0, 0, 0, 0.02], [1, 0.1, 0, 0.02], [1, 0.1, 0, 0.05]]})",
      "script");
  EXPECT_TRUE(s.PositionAt(0.5).isApprox(Eigen::Vector3d(0.05, 0, 0.02)));
  EXPECT_TRUE(s.VelocityAt(0.5).isApprox(Eigen::Vector3d(0.1, 0, 0)));
  EXPECT_TRUE(s.PositionAt(7).isApprox(Eigen::Vector3d(0.1, 0, 0.05)));
  EXPECT_EQ(s.stiffness_n_m, 500.0);
  auto error = [](const std::string& text) {
    try {
      sim::ParseHapticScript(text, "s.json");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error(R"({"format": "hv-haptic/1", "grasp_at": [0, 0, 0],
                      "path": [[1, 0, 0, 0], [0.5, 0, 0, 0]]})"),
            "s.json: /path/1/0: times must not decrease (the waypoint before is at 1.000000 s)");
  EXPECT_NE(error(R"({"format": "hv-haptic/2", "grasp_at": [0, 0, 0], "path": [[0, 0, 0, 0]]})")
                .find("/format: must be \"hv-haptic/1\""),
            std::string::npos);
  EXPECT_NE(error(R"({"format": "hv-haptic/1", "grasp_at": [0, 0, 0], "path": [[0, 0, 0, 0]],
                      "stiffness": 1e9})")
                .find("/stiffness: must be"),
            std::string::npos);
}

}  // namespace
}  // namespace hv
