// The whole exploration on the emulated rig, scored against the scenes'
// truth: the paper's experiments (6.1 two blocks or one, 6.2 cup and saucer)
// and every reference scene, and faults that must leave arcs unknown rather
// than confidently wrong.
#include <algorithm>
#include <filesystem>
#include <functional>

#include <gtest/gtest.h>

#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "server/jobs/explore_job.h"
#include "tests/support/explore_eval.h"

namespace hv {
namespace {

namespace fs = std::filesystem;
constexpr double kRailTolRad = M_PI / 180;  // the 1 degree
constexpr double kAxisTolM = 0.002;         // and 2 mm

struct Explored {
  jobs::ExploreOutput out;
  testing::ExploreScore score;
};

Explored Explore(const scene::Scene& s, const jobs::ExploreJobOptions& options = {}) {
  devices::EmulatedRig rig(s);
  auto r = jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, options);
  EXPECT_TRUE(r.ok()) << r.error;
  if (!r.ok()) return {};
  Explored e{std::move(*r.value), {}};
  e.score = testing::ScoreExplore(s, rig.TruthForEvaluation(), e.out.model,
                                  static_cast<int>(e.out.pushes.size()));
  return e;
}

// Expects the arc of the scene's object `truth_id` to be right; returns it.
const testing::ArcScore* ExpectArcRight(const Explored& e, const std::string& truth_id) {
  for (const auto& a : e.score.arcs) {
    if (a.truth_id != truth_id) continue;
    EXPECT_TRUE(a.Right(kRailTolRad, kAxisTolM))
        << truth_id << ": true " << ToString(a.truth) << ", found " << ToString(a.found) << " at "
        << a.confidence;
    return &a;
  }
  ADD_FAILURE() << "no arc for " << truth_id;
  return nullptr;
}

// Expects the arcs of `truth_ids` right, and no arc of the scene
// confidently wrong.
void ExpectRightAndNoneConfidentlyWrong(const Explored& e,
                                        std::initializer_list<const char*> truth_ids) {
  for (const char* id : truth_ids) ExpectArcRight(e, id);
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
}

// A scene kept in tests/data, as hveval random-scene made it.
scene::Scene TestData(const std::string& file) {
  return scene::LoadSceneFile(std::string(HV_TEST_DATA_DIR) + "/" + file);
}

// Whether some push's outcome says `phrase`.
bool SomePushSays(const Explored& e, const std::string& phrase) {
  for (const auto& p : e.out.pushes)
    if (p.outcome.find(phrase) != std::string::npos) return true;
  return false;
}

// Expects every arc of the scene to be right.
void ExpectEveryArcRight(const Explored& e) {
  for (const auto& a : e.score.arcs)
    EXPECT_TRUE(a.Right(kRailTolRad, kAxisTolM))
        << a.truth_id << ": true " << ToString(a.truth) << ", found " << ToString(a.found);
}

scene::Scene Reference(const std::string& name) {
  return scene::LoadSceneFile((fs::path(HV_SHARED_DIR) / "scenes" / (name + ".json")).string());
}

class ReferenceSceneTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ReferenceSceneTest, EverySupportArcIsRight) {
  if (!fs::exists(fs::path(HV_SHARED_DIR) / "scenes")) GTEST_SKIP() << "no ../shared/scenes";
  const scene::Scene s = Reference(GetParam());
  const Explored e = Explore(s);
  for (const auto& a : e.score.arcs) {
    EXPECT_TRUE(a.Right(kRailTolRad, kAxisTolM))
        << a.truth_id << ": true " << ToString(a.truth) << ", found " << ToString(a.found)
        << (a.node_id.empty() ? " (no node matched)" : "")
        << (a.rail_direction_error_rad
                ? " rail error deg " + std::to_string(*a.rail_direction_error_rad * 180 / M_PI)
                : "")
        << (a.axis_center_error_m ? " axis error mm " + std::to_string(*a.axis_center_error_m * 1e3)
                                  : "");
  }
  EXPECT_TRUE(e.out.model.complete);
  EXPECT_EQ(e.score.nodes, static_cast<int>(s.objects.size()));
  // Every settled arc rests on its pushes.
  for (const auto& a : e.out.model.arcs) {
    if (a.kind == model::ArcKind::kSupport) {
      EXPECT_FALSE(a.pushes.empty()) << a.child;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ReferenceSceneTest,
                         ::testing::Values("cup-and-saucer", "desk", "glued-blocks", "rail-block",
                                           "single-block", "stacked-blocks", "tray-block",
                                           "two-blocks"));

TEST(ExploreTest, TwoTouchingBlocksSplitAndOneBlockStaysWhole) {
  if (!fs::exists(fs::path(HV_SHARED_DIR) / "scenes")) GTEST_SKIP();
  const Explored two = Explore(Reference("two-blocks"));
  EXPECT_EQ(two.score.nodes, 2);
  EXPECT_EQ(two.out.scan.parts.parts.size(), 1u) << "the scan alone sees one object";
  int adjacent = 0;
  for (const auto& a : two.out.model.arcs) adjacent += a.kind == model::ArcKind::kAdjacent;
  EXPECT_EQ(adjacent, 1);
  const Explored one = Explore(Reference("single-block"));
  EXPECT_EQ(one.score.nodes, 1);
  // A free block needs one push, and one back through its centroid when it
  // slid less far than a bound might lie (ClassifyOptions::check_slide_bounded).
  ASSERT_GE(one.out.pushes.size(), 1u);
  ASSERT_LE(one.out.pushes.size(), 2u);
  if (one.out.pushes.size() == 2) {
    EXPECT_NE(one.out.pushes[0].outcome.find("a push back through its centroid checks it"),
              std::string::npos)
        << one.out.pushes[0].outcome;
  }
}

TEST(ExploreTest, MarksNearAnotherObjectDoNotMakeANodeTwoObjects) {
  // The scan gives the desk two of the saucer's rim marks, six in all. Those
  // lie at the saucer's footprint and may be its own: the desk, held at the
  // force limit by its first push, is fixed on that push and not pushed
  // again as if it were two objects.
  if (!fs::exists(fs::path(HV_SHARED_DIR) / "scenes")) GTEST_SKIP();
  const Explored e = Explore(Reference("desk"));
  const model::Node* desk = nullptr;  // the lowest object: 20 mm tall
  for (const auto& n : e.out.scan.model.nodes)
    if (n.kind == model::NodeKind::kObject && (!desk || n.top_height < desk->top_height)) desk = &n;
  ASSERT_NE(desk, nullptr);
  EXPECT_NEAR(desk->top_height, 0.020, 0.002);
  EXPECT_GE(desk->markers.size(), 6u)
      << "the scan gave the desk more marks than one object carries";
  ExpectArcRight(e, "desk");
  for (const auto& p : e.out.pushes)
    EXPECT_EQ(p.outcome.find("it may be two"), std::string::npos) << p.outcome;
}

TEST(ExploreTest, PushesPerObjectStayWithinTheBudget) {
  if (!fs::exists(fs::path(HV_SHARED_DIR) / "scenes")) GTEST_SKIP();
  int pushes = 0, objects = 0;
  for (const char* name : {"cup-and-saucer", "glued-blocks", "single-block", "two-blocks"}) {
    const scene::Scene s = Reference(name);
    pushes += static_cast<int>(Explore(s).out.pushes.size());
    objects += static_cast<int>(s.objects.size());
  }
  EXPECT_LE(pushes, 1.5 * objects);
}

TEST(ExploreTest, ACheckPushOutOfReachIsTurnedRatherThanGivenUp) {
  // random-33: a free block flush against a lower one on an axis. Pushed
  // off-centre it turns away and slows; the push through its centroid that
  // would tell a bound from a turn needs the finger where the neighbour
  // stands. A direction within 40 degrees tests the same side. The scene as
  // the generator made it (hveval random-scene 33), kept.
  const scene::Scene s = TestData("random-33-check-push-blocked.json");
  const Explored e = Explore(s);
  ExpectEveryArcRight(e);
  EXPECT_TRUE(e.out.model.complete);
}

TEST(ExploreTest, ABoundedBoxPushedAwayFromItsFlushNeighbourIsBounded) {
  // random-27's bounded box stands flush beside a free one. Pushed away from
  // it, the box met its bound, and the force limit stopped the finger; but the
  // box, turned a little, was still within 3 mm of its neighbour, so the stop
  // was put down to the neighbour and the box called free at 0.88. Only a
  // neighbour ahead of the push can stop it at the force limit. Pushed back
  // the other way, the box does stop against its neighbour, and that side's
  // limit is taken to be where the neighbour stands.
  const scene::Scene s = TestData("random-27-flush-pairs.json");
  const Explored e = Explore(s);
  const testing::ArcScore* a = ExpectArcRight(e, "obj0");
  ASSERT_TRUE(a);
  const model::Arc* arc = e.out.model.SupportOf(a->node_id);
  ASSERT_TRUE(arc && arc->constraint.reason);
  EXPECT_NE(arc->constraint.reason->find("is where"), std::string::npos) << *arc->constraint.reason;
}

TEST(ExploreTest, ABoundedBoxPressedAgainstItsBoundBesideAFreeOneIsBounded) {
  // random-109: a bounded box flush beside a free one. Pushed back through
  // its centroid, it was pressed against its bound (15.5 N, 13 times the
  // force that slid it, short of the force limit); the free box beside it,
  // its centroid square to the push, was taken as what stopped it, and the
  // bounded box was free at 0.82. A push through the centroid does not turn
  // a body into a neighbour beside it: only one ahead stops it.
  const Explored e =
      Explore(TestData("random-109-bounded-box-pressed-at-its-bound-beside-a-free-one.json"));
  ExpectEveryArcRight(e);
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
  EXPECT_TRUE(SomePushSays(e, "pressed against a bound"));
}

TEST(ExploreTest, ABoundedBoxThatSlidAsideAtItsStopIsBounded) {
  // random-54: a bounded box stands flush beside a free box that was pushed
  // (and settled free) before it. Pushed at its largest moment, it met its
  // bound and slid on along its free axis, its centroid going back against
  // the push, at 6% of the finger; the stop was put down to the neighbour,
  // which its marks showed still, and it was free at 0.83. A free neighbour
  // that did not move held nothing back, and no free body's centroid goes
  // off at more than 75 degrees to the push. The scene as the generator made
  // it (hveval random-scene 54), kept.
  const scene::Scene s = TestData("random-54-bounded-box-beside-a-free-one.json");
  const Explored e = Explore(s);
  ExpectEveryArcRight(e);
  const testing::ArcScore* a = ExpectArcRight(e, "obj0");
  ASSERT_TRUE(a);
  const model::Arc* arc = e.out.model.SupportOf(a->node_id);
  ASSERT_TRUE(arc && arc->constraint.reason);
  EXPECT_NE(arc->constraint.reason->find("went off at"), std::string::npos)
      << *arc->constraint.reason;
}

TEST(ExploreTest, ACarrierWhoseMarksTheChildCoversIsFollowedByItsOutline) {
  // random-36's two cylinders: a free one (radius 30 mm) on a fixed one
  // (35 mm). The carrier's three marks lie on the 5 mm ring the child leaves
  // bare, so the camera lost them while the child was pushed, and the child's
  // motion relative to its carrier was never known (unknown after two pushes).
  // Marks that close to the child now bring the top range image in, and the
  // carrier's outline shows that it stayed still.
  const scene::Scene s = TestData("random-36-carrier-marks-at-the-edge.json");
  const Explored e = Explore(s);
  ASSERT_EQ(e.score.arcs.size(), 2u);
  ExpectEveryArcRight(e);
}

TEST(ExploreTest, ACarrierSeenByTwoCloseMarksLendsItsChildItsUncertainty) {
  // random-34 at 3x noise: a fixed box on a fixed cylinder whose top shows
  // only two marks, 14 mm apart. Their fit turns the carrier by 3 mrad of
  // noise, which moves the child's marks 0.1 mm relative to it; taken as
  // exact, that was a motion, and the box was bounded at 0.99. The carrier's
  // fit covariance now adds to the child's noise.
  const scene::Scene s = TestData("random-34-fixed-on-two-marks-3x-noise.json");
  ExpectArcRight(Explore(s), "obj3");
}

TEST(ExploreTest, TwoCarrierMarksThatBreakRigidityGiveNoCarrierMotion) {
  // random-40 at 3x noise: a rail box slides across a fixed cylinder that
  // shows two marks. One of them was taken over by a mark of the box passing
  // over it; the pair's distance changed by 1.7 mm, their fit turned the
  // carrier by 13 degrees, and the box, relative to it, was bounded at 1.00.
  const scene::Scene s = TestData("random-40-hijacked-carrier-mark-3x-noise.json");
  ExpectArcRight(Explore(s), "obj3");
}

TEST(ExploreTest, ABoundedBoxThatTurnsAtItsStopIsNotAnAxis) {
  // random-7's bounded box stood 0.8 mm from its stop. Pushed off-centre, it
  // slid to the stop and turned about its centroid: before and after, an
  // axis (0.88). Frame by frame, the point it turned about wandered by 14 mm;
  // an axis's stays within 0.01 mm.
  const scene::Scene s = TestData("random-7-bounded-box-turns-at-its-stop.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj3");

  // In the same scene (one exploration serves both, as it is slow under the
  // sanitizers): a free box covers the axis cylinder it stands on, so neither
  // marks nor the outline follow the cylinder when the box is pushed. The
  // box's marks showed the cylinder turn under the finger (an axis), and the
  // box's own motion is taken as relative to a carrier that did not turn, no
  // surer than a guess. It was unknown, then free at 0.5 on a "fixed" carrier.
  ExpectArcRight(e, "obj0");
  const auto* a = ExpectArcRight(e, "obj1");
  ASSERT_TRUE(a && !a->node_id.empty());
  EXPECT_LE(a->confidence, 0.5);
  const model::Arc* arc = e.out.model.SupportOf(a->node_id);
  ASSERT_TRUE(arc && arc->constraint.reason);
  EXPECT_NE(arc->constraint.reason->find("carrier's turn could not be seen"), std::string::npos)
      << *arc->constraint.reason;
}

TEST(ExploreTest, ABoundedChildThatStoppedWhileItsRailCarrierWentOnIsBounded) {
  // random-23 at 3x noise: a bounded cylinder on a rail box. Pushed through
  // its centroid it met its bound after 1 mm, and the finger pushed both on
  // along the rail; the carrier's marks were hidden in a frame, so the end
  // speed was the world's (34%), and the child was free at 0.84.
  const scene::Scene s = TestData("random-23-bounded-on-a-rail-3x-noise.json");
  ExpectArcRight(Explore(s), "obj1");
}

TEST(ExploreTest, ARailCarrierFollowedByItsOutlineNeitherTurnsNorSlidesAcrossItsRail) {
  // random-95 at 3x noise: a pinned box on a rail cylinder it covers. The
  // cylinder, settled as a rail, is followed by its round outline, whose
  // turn is unknown: the box's pin was put 2.4 mm off, and the verdict capped
  // at 0.5 as if the carrier might have turned. A rail does not turn, and of
  // the outline's move only the part along the rail is kept: 2.2 mm off.
  // (The rest is the outline's error along the rail, which no constraint
  // removes: the box hides the cylinder from the top range image.)
  const scene::Scene s = TestData("random-95-axis-on-a-covered-rail-3x-noise.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj0");
  const testing::ArcScore* axis = nullptr;
  for (const auto& a : e.score.arcs)
    if (a.truth_id == "obj1") axis = &a;
  ASSERT_NE(axis, nullptr);
  EXPECT_EQ(axis->found, ConstraintType::kAxis);
  EXPECT_TRUE(axis->parent_right);
  ASSERT_TRUE(axis->axis_center_error_m);
  EXPECT_LT(*axis->axis_center_error_m, 0.0023);
  EXPECT_GT(axis->confidence, 0.5);  // the carrier's turn is known: none
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
}

TEST(ExploreTest, AFixedChildWhoseMarksHoppedInAFastTurnIsFoundAfreshAndFixed) {
  // random-93 at 3x noise: a round box fixed on a bounded carrier that,
  // pinned at its bounds, turned 78 degrees in 13 mm of the finger. Two of the
  // box's three marks hopped onto each other's places on the way; their fit
  // (13 degrees, 1.5 mm off) made the box turn on its carrier: an axis at
  // 0.79. Its pattern, found afresh in the frame after the push, turned with
  // the carrier.
  const scene::Scene s = TestData("random-93-round-box-on-a-turning-carrier-3x-noise.json");
  const Explored e = Explore(s);
  ExpectRightAndNoneConfidentlyWrong(e, {"obj2", "obj3"});
  // The push's outcome says so, with the marks it found.
  EXPECT_TRUE(SomePushSays(e, "found again by 3 of them"));
}

TEST(ExploreTest, ABoxThatRodeOnTheOnePushedStandsOnIt) {
  // random-65: a bounded box overhangs the free box it stands on. No view saw
  // under the overhang, and the scan stood the box on the floor beside what
  // it left in view of the lower one. Pushed, the lower box took it 40 mm
  // along as one rigid body; the box was called free at 1.00 on the floor.
  // It stands on the lower box, which is solid under it.
  const scene::Scene s = TestData("random-65-box-that-overhangs-the-box-it-stands-on.json");
  const Explored e = Explore(s);
  ExpectRightAndNoneConfidentlyWrong(e, {"obj4", "obj5"});
  bool said = false;
  for (const auto& p : e.out.pushes)
    said =
        said || p.outcome.find("stands on " + p.object + ", not on the floor") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(ExploreTest, ACarriersMarkThatTheScanGaveToItsChildStaysWithTheCarrier) {
  // random-53: a free box on a fixed cylinder. The scan gave the box one of
  // the cylinder's marks, seen under the box's edge. Pushed back through its
  // centroid, the box's four went 47 mm and that one stayed within 0.8 mm,
  // 47 mm off their fit: the box was taken as two objects and then bounded
  // at 0.85. It is the cylinder's, as the first push shows (0.2 mm against
  // 10 mm).
  const scene::Scene s = TestData("random-53-carrier-mark-seen-under-its-childs-edge.json");
  const Explored e = Explore(s);
  ExpectRightAndNoneConfidentlyWrong(e, {"obj0", "obj1"});
  EXPECT_TRUE(SomePushSays(e, "stayed within"));
}

TEST(ExploreTest, APinnedBoxWhoseOutlineMissedItsOneMarkIsAnAxis) {
  // random-115: a thin pinned box under a tall free cylinder, one mark of it
  // in view. Pushed, it turned 88 degrees; its outline, half hidden, fitted a
  // 3 degree turn 41 mm off that mark, and it was called bounded at 0.75 and
  // the cylinder unknown. The cylinder's marks put that mark where it was
  // seen: they give its turn.
  const scene::Scene s =
      TestData("random-115-pinned-box-under-a-tall-cylinder-turned-a-quarter.json");
  const Explored e = Explore(s);
  ExpectRightAndNoneConfidentlyWrong(e, {"obj0", "obj1"});
}

TEST(ExploreTest, ABoxFixedOnADiscItCoversTurnsTheDiscWithIt) {
  // random-88: a box fixed on a free disc that it covers but for a rim.
  // Pushed with a moment, both turned 40 degrees; the rim's outline fitted
  // neither from no motion nor from the outlines' shift, and the box was
  // unknown ("its parent's motion was not seen"). Started from the box's
  // motion the fit finds the disc, whose centre went where that motion takes
  // it: it turned with the box, on which the box did not move.
  const Explored e = Explore(TestData("random-88-box-fixed-on-a-disc-it-covers.json"));
  ExpectRightAndNoneConfidentlyWrong(e, {"obj4", "obj5"});
  EXPECT_TRUE(SomePushSays(e, "taken as turned with it"));
}

TEST(ExploreTest, ACupPinnedAtItsSaucersCentreDoesNotTurnTheSaucerWithIt) {
  // The desk at 3x noise with half the marks hidden: the saucer shows no mark
  // and the cup, pinned at the saucer's centre, turned under the finger. The
  // saucer's round outline went where the cup's motion takes its centre, as
  // it would had the two turned as one; but a cup turning on its pin over a
  // saucer that slid puts it there too. Taken as one, the cup was fixed at
  // 0.50; the two readings agree, and the saucer's turn stays unseen.
  if (!fs::exists(fs::path(HV_SHARED_DIR) / "scenes")) GTEST_SKIP() << "no ../shared/scenes";
  scene::Scene s = Reference("desk");
  s.devices.range_sensor.noise_m *= 3;
  s.devices.camera.noise_dn *= 3;
  s.devices.faults.occluded_marks = 0.5;
  const Explored e = Explore(s);
  ExpectArcRight(e, "cup");
  EXPECT_FALSE(SomePushSays(e, "taken as turned with it"));
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
}

TEST(ExploreTest, ABoxWhoseTwoMarksGaveNoMotionIsFollowedByItsOutline) {
  // random-50 at 3x noise with half the marks hidden: a free box shows two of
  // its four marks, and after its push they were 0.55 mm rms off any rigid
  // motion. With no spare mark it had no motion, its node stayed behind, and
  // no node matched the box. A top range image taken before a push on a body
  // with only two marks lets its outline follow it instead.
  const scene::Scene s = TestData("random-50-free-box-two-marks-3x-noise-half-hidden.json");
  const Explored e = Explore(s);
  ExpectRightAndNoneConfidentlyWrong(e, {"obj1"});
  EXPECT_TRUE(SomePushSays(e, "followed by its outline in the range images"));
}

TEST(ExploreTest, ABoundedBoxThatSlidAlongItsBoundOffTheFingersLineIsBounded) {
  // random-28: pushed back through its centroid, a bounded box stayed on the
  // finger's line (0.4 mm off it) but went off at 41 degrees at 46% of the
  // finger's speed, along its bound, and was called free at 0.86.
  const scene::Scene s = TestData("random-28-bounded-box-that-slid-along-its-bound.json");
  const Explored e = Explore(s);
  ExpectRightAndNoneConfidentlyWrong(e, {"obj0", "obj1", "obj2"});
}

TEST(ExploreTest, ABoxWhoseLowerPartTheScanGaveToTheSlabBesideItStandsOnTheFloor) {
  // random-99: a free box flush beside a fixed slab 17 mm tall. The scan gave
  // the box's lower 17 mm to the slab and stood the rest on it; a push back
  // met the slab's side, and the box was bounded at 1.00 on its "carrier".
  // Where the first push took it from, the floor shows, not the slab's top.
  const scene::Scene s = TestData("random-99-free-box-flush-beside-a-low-slab.json");
  const Explored e = Explore(s);
  ExpectRightAndNoneConfidentlyWrong(e, {"obj0", "obj1"});
  EXPECT_TRUE(SomePushSays(e, "its lower part was not"));
}

TEST(ExploreTest, AChildPushedClearOfItsCarrierStandsBesideItOnlyWhereItWasFlushWithIt) {
  // random-668: a free box flush beside a low bounded box of the same depth.
  // The scan gave the free box's lower 17 mm to the low box and stood the
  // rest on it; the low box's pushes moved it, so no look under the free box
  // could tell, and the free box went 50 mm, clear of its "carrier", and
  // stayed free on it at 1.00.
  // random-44: a free box on a rail disc, which the scan saw only where the
  // box left it in view. Pushed, the box went 34 mm past the disc's
  // footprint; it did not reach the disc's outline at the scan, so it was
  // never beside it, and it stays on it.
  for (const auto& [file, beside] :
       {std::pair{"random-668-free-box-pushed-clear-of-the-low-box-it-was-given.json", true},
        std::pair{"random-44-free-box-on-a-rail-disc-pushed-past-its-footprint.json", false}}) {
    SCOPED_TRACE(file);
    const Explored e = Explore(TestData(file));
    ExpectRightAndNoneConfidentlyWrong(e, {"obj0", "obj1"});
    EXPECT_EQ(SomePushSays(e, "which could not hold it there"), beside);
  }
}

TEST(ExploreTest, APinnedChildOfARailIsAnAxisThoughOneOfTheRailsTwoMarksWasOff) {
  // random-76 at 3x noise: a box pinned on a rail cylinder that it overhangs,
  // which the scan stood on the floor until the cylinder's push took it
  // along. The cylinder is followed by two marks, one seen past the box's
  // edge; their fit turned it by 5 mrad, 0.2 mm off at that mark, and the
  // box's second push no longer fitted its pin: bounded at 1.00. A rail on
  // the floor does not turn: its marks' mean slide along it is its motion,
  // and their spread about it the child's extra noise.
  const scene::Scene s =
      TestData("random-76-box-pinned-on-a-rail-cylinder-it-overhangs-3x-noise.json");
  const Explored e = Explore(s);
  ExpectRightAndNoneConfidentlyWrong(e, {"obj3", "obj4"});
}

TEST(ExploreTest, APinnedBoxWhoseScannedCentroidMissedItsPinIsAnAxis) {
  // random-117 at 3x noise: a wide cylinder covers most of the pinned box it
  // stands on, and the scan put the box's centroid 6 mm off its pin. Pushed,
  // the box turned 1.6 rad about one point that stayed within 0.6 mm, but the
  // axis model's prior at the centroid lost to a free motion: the box stopped
  // turning, was called bounded, and a push through the centroid was blocked
  // (bounded at 0.99). The prior now sits at the steady pin. Since the scan
  // keeps the box whole (a ragged piece of its end beyond the cylinder was an
  // object of its own), the cylinder's push turns it 93 degrees, and its two
  // marks, tracked, swapped places: a turn of 87 degrees the other way, its
  // pin 70 mm off, and the cylinder was taken to have left it. The pairing
  // that keeps the pin is taken.
  const scene::Scene s = TestData("random-117-pinned-box-under-a-wide-cylinder-3x-noise.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj0");
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
}

TEST(ExploreTest, ABoxThatLostItsMarksOnTheWayIsFoundByItsFootprintAfterThePush) {
  // random-703 at 3x noise: a bounded box with three marks carries a free
  // one. Pushed back through its centroid, it went 35 mm to its bound, and
  // two of its marks went under its child on the way. No top image had been
  // taken before that push (three marks seemed enough), so nothing gave its
  // motion, and its node stayed 25 mm from where it was: it matched no true
  // object, and its child none either. Its footprint, fitted in a top range
  // image taken after the push, moves it there.
  const scene::Scene s =
      TestData("random-703-bounded-box-lost-its-marks-under-its-child-3x-noise.json");
  const Explored e = Explore(s);
  EXPECT_TRUE(SomePushSays(e, "found by its footprint in the top range image after the push"));
  ExpectArcRight(e, "obj0");
  ExpectArcRight(e, "obj1");
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
}

TEST(ExploreTest, ACarrierWhoseMarksWereLostIsFollowedByItsOutlineOnTheRetry) {
  // random-72: a bounded box on a carrier whose marks the first push never
  // saw (its child hid them), though they lay clear of the child's
  // footprint. The retry was as blind, twice, and the arc stayed unknown.
  // After a push that lost the carrier's marks, the next one films its
  // outline too.
  const scene::Scene s = TestData("random-72-carrier-marks-hidden-under-its-child.json");
  ExpectArcRight(Explore(s), "obj2");
}

TEST(ExploreTest, ACarrierItsChildCoversIsFollowedByItsSidesSeenFromTheSide) {
  // random-236: a cup pinned on a rail carrier whose top it covers, but for
  // a rim too thin to fit from the top view (11 of 27 pixels within 3 mm):
  // the carrier's motion went unseen and the cup stayed unknown. Seen from
  // the side too, the carrier's sides give its motion, and the cup is an axis.
  const scene::Scene s = TestData("random-236-pinned-cup-covering-its-rail-carrier.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj1");
  EXPECT_TRUE(SomePushSays(e, "fitted from the top and from the side"));
  jobs::ExploreJobOptions top_only;
  top_only.side_view_outline = false;
  const Explored from_top = Explore(s, top_only);
  for (const auto& a : from_top.score.arcs) {
    if (a.truth_id == "obj1") {
      EXPECT_EQ(a.found, ConstraintType::kUnknown);
    }
  }
}

// The rig's range sensor and manipulator as they are, counting the range
// images taken once a push has been made.
class CountingRangeSensor final : public devices::RangeSensor {
 public:
  CountingRangeSensor(devices::RangeSensor* inner, const bool* pushed)
      : inner_(inner), pushed_(pushed) {}
  PinholeIntrinsics intrinsics() const override { return inner_->intrinsics(); }
  devices::DeviceResult<RangeImage> Capture(const Eigen::Isometry3d& world_T_sensor) override {
    if (*pushed_) ++after_first_push;
    return inner_->Capture(world_T_sensor);
  }
  int after_first_push = 0;

 private:
  devices::RangeSensor* inner_;
  const bool* pushed_;
};

class NotingManipulator final : public devices::Manipulator {
 public:
  explicit NotingManipulator(devices::Manipulator* inner) : inner_(inner) {}
  devices::DeviceResult<Eigen::Isometry3d> MoveSensorTo(const Eigen::Isometry3d& pose) override {
    return inner_->MoveSensorTo(pose);
  }
  devices::DeviceResult<devices::PushRecord> Push(
      const devices::PushRequest& request, double frame_interval_s,
      const std::function<void(double t_s)>& during) override {
    pushed = true;
    return inner_->Push(request, frame_interval_s, during);
  }
  bool pushed = false;

 private:
  devices::Manipulator* inner_;
};

TEST(ExploreTest, TheSideIsSeenAgainAfterAPushOnlyForAnOutlineFit) {
  // random-236 (the cup pinned on its covered rail carrier) and the desk
  // (the saucer's marks lie beside its cup, at risk under it): a push whose
  // carrier may have to be followed by its outline is seen from the side and
  // from the top before it. After it, the side again only where an outline is
  // fitted; where the camera followed the marks after all, the move and the
  // image are saved.
  int side_before_unused = 0, side_after = 0;
  for (const scene::Scene& s :
       {TestData("random-236-pinned-cup-covering-its-rail-carrier.json"), Reference("desk")}) {
    SCOPED_TRACE(s.name);
    devices::EmulatedRig rig(s);
    NotingManipulator manipulator(&rig.manipulator());
    CountingRangeSensor sensor(&rig.range_sensor(), &manipulator.pushed);
    auto r = jobs::RunExplore({sensor, rig.camera(), manipulator}, s.name, {});
    ASSERT_TRUE(r.ok()) << r.error;
    ASSERT_FALSE(r.value->pushes.empty());
    // Every image the logs name was taken, and no other: those after the
    // first push began, and the first push's after it.
    int logged = 0;
    for (const auto& p : r.value->pushes) {
      const auto& taken = p.range_images;
      const auto has = [&](const char* v) {
        return std::find(taken.begin(), taken.end(), v) != taken.end();
      };
      logged += static_cast<int>(taken.size());
      if (has("side after")) {
        ++side_after;
        EXPECT_TRUE(has("side before")) << p.outcome;
        EXPECT_NE(p.outcome.find("outline"), std::string::npos) << p.outcome;
      } else if (has("side before")) {
        ++side_before_unused;
      }
    }
    const auto& first = r.value->pushes.front().range_images;
    logged -= static_cast<int>(std::count_if(first.begin(), first.end(), [](const std::string& v) {
      return v.find("before") != std::string::npos;
    }));
    EXPECT_EQ(sensor.after_first_push, logged);
  }
  EXPECT_GE(side_after, 1);          // random-236's carrier, fitted from the side
  EXPECT_GE(side_before_unused, 1);  // the desk's saucer, followed by its marks
}

TEST(ExploreTest, MarksOfANeighbourThatTheScanGaveToATallerBoxGoBackToIt) {
  // random-82: two marks of a low free box, seen past the edge of a taller
  // box beside it, were the taller box's. Pushed, the low box took them
  // along, and the taller box was split in two: a phantom object, fixed, and
  // two pushes spent on it. Put on the low box's top along the camera's
  // rays, those marks lie on it and moved with it: they are given back.
  const scene::Scene s = TestData("random-82-neighbours-marks-given-to-a-taller-box.json");
  const Explored e = Explore(s);
  EXPECT_EQ(e.score.extra_nodes, 0);
  EXPECT_EQ(e.score.nodes, static_cast<int>(s.objects.size()));
  EXPECT_TRUE(SomePushSays(e, "marks moved with"));
  ExpectArcRight(e, "obj1");
  ExpectArcRight(e, "obj2");
}

TEST(ExploreTest, TwoTouchingBoxesAreSplitThoughTheMarksOfTheOnePushedFarAreLessSure) {
  // random-2: two free boxes the scan saw as one. Pushed, one went 45 mm
  // and the other 8 mm; the far one's marks missed its own rigid motion by
  // 0.3 mm, which a 4-sigma gate for still marks refused, so the pair stayed
  // one object and the second box was never found.
  const scene::Scene s = TestData("random-2-touching-boxes-one-pushed-far.json");
  const Explored e = Explore(s);
  EXPECT_EQ(e.score.extra_nodes, 0);
  ExpectArcRight(e, "obj5");
  ExpectArcRight(e, "obj6");
}

TEST(ExploreTest, ABoundedChildThatSlidShortIsCheckedBackThroughItsCentroid) {
  // random-75: a bounded box on a fixed plate, whose top left room for only
  // a 10 mm push. It turned and slid 4.6 mm without a stop, and was called
  // free at 0.74. A push back through its centroid finds its bound.
  const scene::Scene s = TestData("random-75-bounded-child-pushed-short.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj2");
  EXPECT_TRUE(SomePushSays(e, "a push back through its centroid checks it"));
}

TEST(ExploreTest, ABoundedChildWithNoRoomBackIsCheckedAcross) {
  // random-229: a bounded box on a free carrier. Pushed with a moment, it
  // slid 7.8 mm without a stop (free at 0.77); the way back through its
  // centroid had room for only 12.5 mm, too short to meet most bounds. At
  // right angles there was room: that check took the carrier along.
  const scene::Scene s = TestData("random-229-bounded-child-with-no-room-back.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj4");
  EXPECT_TRUE(SomePushSays(e, "took the carrier"));
}

TEST(ExploreTest, ACheckWithRoomForHalfOfABoundsReachIsMade) {
  // random-180: a bounded box on a small carrier. Pushed with a moment, it
  // slid 9.1 mm without a stop. The check had 12.5 mm of room, less than a
  // bound's range (25 mm), and was not made: free at 0.79. The same way
  // again a bound on that side lies within 16 mm, and 12.5 mm covers more
  // than half of it: the check is made, and meets the bound.
  const Explored e = Explore(TestData("random-180-bounded-child-with-12-mm-of-room.json"));
  ExpectArcRight(e, "obj5");
  EXPECT_TRUE(SomePushSays(e, "checked the same way again"));
  // random-240 at 3x noise: a bounded child that slid 9.6 mm, with 12.5 mm
  // of room the same way and 19.8 mm across. The way with more room is still
  // taken first: 12.5 mm the same way slid freely (free at 0.81), across it
  // met the bound.
  scene::Scene noisy = TestData("random-240-bounded-child-checked-across-at-3x.json");
  noisy.devices.range_sensor.noise_m *= 3;
  noisy.devices.camera.noise_dn *= 3;
  ExpectArcRight(Explore(noisy), "obj3");
}

TEST(ExploreTest, ACheckWithLittleRoomBackGoesTheSameWayAgain) {
  // random-445: a bounded box (limits up to 18 mm) on a fixed cylinder.
  // Pushed with a moment, it slowed to a quarter of the finger's speed: a
  // bound or a turn. Back through its centroid the cylinder's top left
  // 12.5 mm, short of the 38 mm a bound on that side may lie at; it slid all
  // of it and was called free at 0.86. The same way again, it met its bound
  // 8 mm on.
  const scene::Scene s = TestData("random-445-bounded-box-with-little-room-back.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj3");
  EXPECT_TRUE(SomePushSays(e, "checked the same way again"));
}

TEST(ExploreTest, ANodeWithTwoObjectsMarksHeldStillIsPushedAtItsOtherPart) {
  // random-576: a fixed box and a free one flush beside it, 1 mm lower, seen
  // by the scan as one object with 8 marks. The first push met the fixed end
  // and was held at the force limit with a moment, and the node was fixed at
  // 0.85: the free box was never touched. A node with more marks than one
  // object carries is pushed again, at its far part: the free box slides
  // off, and its marks split it off.
  const scene::Scene s = TestData("random-576-fixed-box-merged-with-a-flush-free-one.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj1");
  ExpectArcRight(e, "obj2");
  EXPECT_TRUE(SomePushSays(e, "split off it as an object of its own"));
}

TEST(ExploreTest, ACheckPushThatLostTheCarriersMarksSettlesNothingAndIsMadeAgain) {
  // random-620: a bounded box on a bounded box slid 12 mm with no stop and
  // was checked back through its centroid. That push hid all of the
  // carrier's marks, so it told nothing; read against a carrier that had
  // moved unseen, the first slide alone then said free at 0.91. The check is
  // made again, with the carrier followed in range images, and meets the
  // bound. (The carrier's node stays where it stood before the blind push,
  // which moved it unseen: the scene scores the carrier unmatched, and so
  // the child's parent wrong; its type is what this asserts.)
  const Explored e = Explore(TestData("random-620-check-push-that-hid-the-carriers-marks.json"));
  bool seen = false;
  for (const auto& a : e.score.arcs) {
    if (a.truth_id != "obj2") continue;
    seen = true;
    EXPECT_TRUE(a.type_right) << "found " << ToString(a.found) << " at " << a.confidence;
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
  EXPECT_TRUE(SomePushSays(e, "its parent's motion was not seen"));
}

TEST(ExploreTest, AStopAfterPushingAFreeNeighbourAheadIsTheBodysOwn) {
  // random-509: a bounded box, checked back through its centroid, pushed a
  // free box (already known free) 9.4 mm ahead of it until the force limit
  // stopped both. The stop was put on the neighbour, and the bounded box was
  // free at 0.85. A free neighbour that went along holds nothing back.
  const Explored known =
      Explore(TestData("random-509-bounded-box-that-pushed-a-known-free-one.json"));
  ExpectArcRight(known, "obj2");
  EXPECT_TRUE(SomePushSays(known, "the force limit stopped o4, not o3"));
  // random-537: the same, with a neighbour not yet pushed (16.3 mm ahead);
  // the stop is read anew when that neighbour's own push shows it free.
  const Explored later =
      Explore(TestData("random-537-bounded-box-that-pushed-a-free-one-found-free-later.json"));
  ExpectArcRight(later, "obj0");
  EXPECT_TRUE(SomePushSays(later, "is free: the stop was o1's own"));
}

TEST(ExploreTest, ARailSlidAlongTheOtherWayWhereTheFingerCannotReachItsWay) {
  // random-178 at 3x noise: a rail box slid 1.7 mm under a push across its
  // rail. The push along the rail that measures its direction could not be
  // made from where the finger had to start (a free box stood flush there).
  // Turned 40 degrees off the rail, it jammed, and so did the next, 40
  // degrees off the other way: held both ways, fixed at 0.80. Along the
  // rail the other way it slides 40 mm.
  const scene::Scene s = TestData("random-178-rail-box-beside-a-flush-free-box-3x-noise.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj1");
}

TEST(ExploreTest, AStackSeenAsOneIsSplitWhenAPushLeavesItsLowerLayerBehind) {
  // random-49: a rail disc on a fixed disc of nearly its radius. From above
  // no step shows, and the scan saw one object; its marks are the top
  // disc's. A push slid the top disc 12 mm along its rail, and the top range
  // image showed the fixed disc's top where the object had been.
  const scene::Scene s = TestData("random-49-stack-of-two-discs.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj2");
  ExpectArcRight(e, "obj3");
  EXPECT_TRUE(SomePushSays(e, "it left a layer behind"));
}

TEST(ExploreTest, AChildThatSlidATenthOfAMillimetreAlongOneLineBothWaysIsHeld) {
  // random-91 at 3x noise: a fixed box on an axis carrier. Relative to the
  // carrier it slid 0.1 mm under each of three pushes, and the rail model
  // fitted that noise best. It was slid along the rail twice the same way,
  // and left unknown ("a rail at its end, or held"). Slid back the other
  // way, still 0.1 mm: held, so fixed.
  const scene::Scene s = TestData("random-91-fixed-on-an-axis-carrier-3x-noise.json");
  ExpectArcRight(Explore(s), "obj3");
}

TEST(ExploreTest, ACoveredCylinderOnItsAxisIsSeenToTurnByTheBoxFixedOnIt) {
  // random-80 at 3x noise: a box fixed on a cylinder on its axis covers it,
  // so the cylinder has no marks and its round outline shows no turn. Pushed
  // at its side, it turned 1.4 degrees before the force limit, and the box
  // with it; it was called fixed at 0.50 ("round and never turned"), and the
  // box, pushed, turned both, so it seemed to move on its carrier (bounded).
  // The box's marks now stand for the cylinder's motion, and a child that
  // turns about its carrier's known axis turns with it.
  const scene::Scene s = TestData("random-80-fixed-box-on-a-covered-axis-cylinder-3x-noise.json");
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj1");
  ExpectArcRight(e, "obj2");
  EXPECT_TRUE(SomePushSays(e, "marks, which rode on it"));
  EXPECT_TRUE(SomePushSays(e, "taken as its carrier's turn"));
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
}

TEST(ExploreTest, UnderOccludedMarksALowBoxFlushAgainstATallerOneFollowsItsOwnOutline) {
  // random-3 with half the marks hidden: both boxes are tracked by their
  // outlines in the top range images. The low box's fit settled on the
  // taller box's sides, which stand in its height band, and both nodes ended
  // 30 and 46 mm from their objects (no node matched either). Points on a
  // neighbour's footprint are now the neighbour's.
  scene::Scene s = TestData("random-3-low-box-flush-against-a-taller-one.json");
  s.devices.faults.occluded_marks = 0.5;
  const Explored e = Explore(s);
  EXPECT_EQ(e.score.extra_nodes, 0);
  ExpectArcRight(e, "obj0");
  ExpectArcRight(e, "obj1");
}

TEST(ExploreTest, AnEndSpeedIsNotMeasuredOnFramesTheTrackerCoastedThrough) {
  // random-96 at 3x noise with half the marks hidden: the free box's marks
  // were lost for the whole of its check push through the centroid and found
  // again only after it. Its path over the push was a prediction that had
  // never seen it move, still, so the push ended at 0% of the finger's speed:
  // a stop, bounded at 1.00. Coasted frames now give no end speed.
  scene::Scene s = TestData("random-96-free-box-whose-marks-are-hidden-3x-noise.json");
  s.devices.faults.occluded_marks = 0.5;
  const Explored e = Explore(s);
  ExpectArcRight(e, "obj1");
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
}

TEST(ExploreTest, AFingerThatMissedTriesAgainThroughTheCentroid) {
  // random-26 at 3x noise: the carving gave a cylinder on a turning box a
  // footprint with a corner outside the real cylinder, and the push with the
  // largest moment aimed there: the finger touched nothing, twice, and the
  // arc stayed unknown. The retry now goes through the centroid.
  const scene::Scene s = TestData("random-26-missed-cylinder-3x-noise.json");
  ExpectArcRight(Explore(s), "obj1");
}

TEST(ExploreTest, ACarrierThatSlidUnderItsChildIsNotTakenAsStill) {
  // random-32: an axis cylinder on a rail cylinder about as wide. Pushed, the
  // child turned and dragged its carrier a few millimetres along the rail,
  // right under it. The top range images around the carrier, all floor, did
  // not change, so it was "still", and the child's turn about a point that
  // moved was called bounded at 1.00. Only the carrier's own returns tell.
  const scene::Scene s = TestData("random-32-carrier-slides-under-its-child.json");
  const Explored e = Explore(s);
  EXPECT_EQ(e.score.ConfidentlyWrong(), 0);
  for (const auto& a : e.score.arcs) {
    if (a.truth_id != "obj2") continue;
    EXPECT_TRUE(a.found == ConstraintType::kAxis || a.found == ConstraintType::kUnknown)
        << "found " << ToString(a.found) << " at " << a.confidence;
  }
}

TEST(ExploreTest, WithEveryMarkHiddenOutlinesStandInAndNoArcIsWrong) {
  // The camera sees no mark: what the pushes did comes from the outlines in
  // the range images, coarser than marks. Each arc is then right, or
  // unknown with the reason; the model is not complete. (Once the saucer was
  // seen from the side, the cup, round, whose outline shows no turn, did not
  // move and was fixed at 0.50: an axis it could not tell from fixed.)
  scene::Scene s = scene::DefaultScene();
  s.devices.faults.occluded_marks = 1.0;
  const Explored e = Explore(s);
  EXPECT_FALSE(e.out.model.complete);
  int right = 0;
  for (const auto& a : e.score.arcs) {
    if (a.type_right && a.parent_right) {
      ++right;
      continue;
    }
    EXPECT_EQ(a.found, ConstraintType::kUnknown) << a.truth_id << " -> " << a.node_id;
    const model::Arc* arc = a.node_id.empty() ? nullptr : e.out.model.SupportOf(a.node_id);
    ASSERT_TRUE(arc && arc->constraint.reason) << a.truth_id;
    EXPECT_FALSE(arc->constraint.reason->empty());
  }
  std::printf("hidden_marks_arcs_right=%d/%zu\n", right, e.score.arcs.size());
}

TEST(ExploreTest, FaultsNeverGiveAConfidentWrongClass) {
  for (int fault = 0; fault < 2; ++fault) {
    for (const scene::Scene& base : {scene::DefaultScene()}) {
      scene::Scene s = base;
      if (fault == 0) s.devices.faults.slipping_finger = true;
      if (fault == 1) s.devices.faults.occluded_marks = 0.5;
      const Explored e = Explore(s);
      EXPECT_EQ(e.score.ConfidentlyWrong(), 0) << "fault " << fault;
    }
  }
}

TEST(ExploreTest, AFingerWithNoGripGivesNoConfidentWrongClass) {
  // The scenes (as hveval random-scene made them) where a finger with no
  // grip gave a confident wrong class, each at 1.00 or 0.99 before:
  //  - random-12, random-113: a free box pushed through its centroid turned
  //    off the finger's line (nothing holds it on it), slowed, and was called
  //    bounded; the push ended 28 mm beside the centroid, or its end was not
  //    seen;
  //  - random-25: a pinned cylinder whose hull the carving squared (86% of
  //    its rectangle) never turned, as no round axis can under a normal
  //    force alone, and was called fixed;
  //  - random-111 at 3x noise: a bounded carrier called a rail (0.74), held
  //    to its rail though its marks strayed 7 mm from a rail's slide, made
  //    its bounded child a rail at 0.98;
  //  - random-26 at 3x noise: the finger grazed a free box on a turned axis
  //    carrier (0.02 N over 10 mm, 0.07 mm of motion), which was taken as
  //    "did not move: fixed, or a rail across that push", then a rail at
  //    0.91. A graze tells nothing: the box is pushed again.
  for (const char* file : {"random-12-free-box-a-finger-with-no-grip-turns-off.json",
                           "random-113-free-box-on-a-free-box-a-finger-with-no-grip-turns-off.json",
                           "random-25-nearly-round-pinned-cylinder.json",
                           "random-111-child-of-a-carrier-taken-for-a-rail-3x-noise.json",
                           "random-26-free-box-a-finger-with-no-grip-grazed-3x-noise.json"}) {
    scene::Scene s = TestData(file);
    s.devices.faults.slipping_finger = true;
    const Explored e = Explore(s);
    EXPECT_EQ(e.score.ConfidentlyWrong(), 0) << file;
    for (const auto& a : e.score.arcs) {
      if (a.Right(kRailTolRad, kAxisTolM)) continue;
      EXPECT_LT(a.confidence, 0.9) << file << " " << a.truth_id << ": true " << ToString(a.truth)
                                   << ", found " << ToString(a.found);
    }
  }
}

TEST(ExploreTest, ACameraThatFailsMidwayLeavesTheRestUnknownWithTheReason) {
  const scene::Scene s = scene::DefaultScene();
  devices::EmulatedRig rig(s);
  // After the first push the camera stops answering.
  auto fail_camera = [&](const model::Model&) {
    scene::DeviceFaults f;
    f.camera_timeout = true;
    rig.SetFaults(f);
  };
  const auto r = jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, {},
                                  nullptr, false, fail_camera);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_FALSE(r.value->model.complete);
  EXPECT_EQ(r.value->pushes.size(), 1u);
  int unknown_with_camera = 0, settled = 0;
  for (const auto& a : r.value->model.arcs) {
    if (a.kind != model::ArcKind::kSupport) continue;
    if (a.constraint.type == ConstraintType::kUnknown) {
      ASSERT_TRUE(a.constraint.reason);
      unknown_with_camera += a.constraint.reason->find("camera") != std::string::npos;
    } else {
      ++settled;
    }
  }
  EXPECT_EQ(settled, 1);
  EXPECT_EQ(unknown_with_camera, 2);
}

TEST(ExploreTest, TwentyPercentRangeDropoutStillGivesTheRightModel) {
  // Issue 8's worst dropout, on the reference scenes with every kind of arc.
  for (const char* name : {"desk", "tray-block"}) {
    scene::Scene s = Reference(name);
    s.devices.range_sensor.dropout = 0.2;
    const Explored e = Explore(s);
    EXPECT_EQ(e.score.ConfidentlyWrong(), 0) << name;
    int right = 0, unknown = 0;
    for (const auto& a : e.score.arcs) {
      right += a.Right(M_PI / 180, 0.002);
      unknown += !a.Right(M_PI / 180, 0.002) && a.found == ConstraintType::kUnknown;
      if (!a.Right(M_PI / 180, 0.002))
        std::printf("  %s: truth %s, found %s (%.2f), parent %s\n", a.truth_id.c_str(),
                    std::string(ToString(a.truth)).c_str(), std::string(ToString(a.found)).c_str(),
                    a.confidence, a.parent_right ? "right" : "wrong");
    }
    EXPECT_EQ(right + unknown, static_cast<int>(e.score.arcs.size()))
        << name << ": every arc right, or unknown";
    std::printf("%s at 20%% dropout: %d of %zu arcs right, %d unknown\n", name, right,
                e.score.arcs.size(), unknown);
  }
}

TEST(ExploreTest, AManipulatorTimeoutLeavesTheRestUnknownWithTheReason) {
  const scene::Scene s = scene::DefaultScene();
  devices::EmulatedRig rig(s);
  auto fail_arm = [&](const model::Model&) {
    scene::DeviceFaults f;
    f.manipulator_timeout = true;
    rig.SetFaults(f);
  };
  const auto r = jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, {},
                                  nullptr, false, fail_arm);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_FALSE(r.value->model.complete);
  int unknown_with_reason = 0, settled = 0;
  for (const auto& a : r.value->model.arcs) {
    if (a.kind != model::ArcKind::kSupport) continue;
    if (a.constraint.type == ConstraintType::kUnknown) {
      ASSERT_TRUE(a.constraint.reason) << a.child;
      unknown_with_reason += a.constraint.reason->find("manipulator") != std::string::npos;
      // Tried again once, not to the budget's end.
      EXPECT_NE(a.constraint.reason->find("failed twice"), std::string::npos)
          << *a.constraint.reason;
    } else {
      ++settled;
    }
  }
  EXPECT_GE(settled, 1);
  EXPECT_EQ(settled + unknown_with_reason, 3) << "every arc settled or unknown naming the arm";
}

TEST(ExploreTest, ARangeSensorTimeoutFailsTheScanNamingTheDevice) {
  scene::Scene s = scene::DefaultScene();
  s.devices.faults.range_sensor_timeout = true;
  devices::EmulatedRig rig(s);
  const auto r = jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find("range sensor"), std::string::npos) << r.error;
}

TEST(ExploreTest, BadOptionsAreRefusedByName) {
  scene::Scene s = scene::DefaultScene();
  devices::EmulatedRig rig(s);
  jobs::ExploreJobOptions o;
  o.push_budget_per_object = 0;
  const auto r = jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, o);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("push_budget_per_object"), std::string::npos) << r.error;
  jobs::ExploreJobOptions per_object;
  per_object.marks_per_object = -1;
  const auto r1 =
      jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, per_object);
  EXPECT_NE(r1.error.find("marks_per_object"), std::string::npos) << r1.error;
  // Options of the parts it runs, named with their group.
  jobs::ExploreJobOptions rail;
  rail.classify.rail_direction_sigma_rad = 0;
  const auto r2 =
      jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, rail);
  EXPECT_NE(r2.error.find("classify: rail_direction_sigma_rad"), std::string::npos) << r2.error;
  jobs::ExploreJobOptions marks;
  marks.scan.scan.marks.max_area_ratio = 0.9;
  const auto r3 =
      jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, marks);
  EXPECT_NE(r3.error.find("scan: marks: min_area_ratio"), std::string::npos) << r3.error;
  EXPECT_EQ(rig.robot_time_s(), 0.0);
}

}  // namespace
}  // namespace hv
