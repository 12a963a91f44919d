// The scan end to end on the emulators: the initial graph of every reference
// scene is right (objects, parents, adjacency, free arcs, centroids within
// 2 mm, IoU >= 0.9), and bad observations fail with a reason.
#include "server/jobs/scan_job.h"

#include <filesystem>
#include <functional>
#include <optional>

#include <gtest/gtest.h>

#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "solver/model/model_json.h"
#include "tests/support/scan_eval.h"

namespace hv::jobs {
namespace {

constexpr double kCentroidTolM = 0.002;
constexpr double kMinIoU = 0.9;
constexpr double kVoxelM = 0.6 / 256;  // the carving's default voxel

Result<scan::ScanOutput> Scan(devices::EmulatedRig& rig, const std::string& name) {
  return RunScan({rig.range_sensor(), rig.camera(), rig.manipulator()}, name);
}

// A scene kept in tests/data/, scanned and scored (and its line printed);
// nothing when the scan failed, which is a test failure.
std::optional<hv::testing::ScanScore> ScoreDataScene(const std::string& file) {
  const scene::Scene s = scene::LoadSceneFile(std::string(HV_TEST_DATA_DIR) + "/" + file);
  devices::EmulatedRig rig(s);
  const auto out = Scan(rig, s.name);
  if (!out.ok()) {
    ADD_FAILURE() << file << ": " << out.error;
    return std::nullopt;
  }
  auto score = hv::testing::ScoreScan(s, rig.TruthForEvaluation(), *out.value);
  std::printf("%s\n", score.Line(s.name).c_str());
  return score;
}

// Every object found once, on its true carrier, with the true adjacency and
// free arcs, and centred within `max_centroid_m` (3 mm unless told).
void ExpectEveryObjectFoundAndPlaced(const hv::testing::ScanScore& score, const std::string& name,
                                     double max_centroid_m = 0.003) {
  EXPECT_EQ(score.found_objects, score.expected_objects) << name;
  EXPECT_EQ(score.matched, score.expected_objects) << name;
  EXPECT_EQ(score.parents_right, score.expected_objects) << name;
  EXPECT_TRUE(score.adjacency_right && score.free_arcs_right) << name;
  EXPECT_LT(score.max_centroid_error_m, max_centroid_m) << name;
}

// A scene kept in tests/data/, scanned and scored: every object found and
// placed (see above), or all of it right (AllRight at the 2 mm tolerance).
void ExpectDataSceneFoundAndPlaced(const std::string& file) {
  const auto scored = ScoreDataScene(file);
  ASSERT_TRUE(scored);
  ExpectEveryObjectFoundAndPlaced(*scored, file);
}

void ExpectDataSceneAllRight(const std::string& file) {
  const auto scored = ScoreDataScene(file);
  ASSERT_TRUE(scored);
  EXPECT_TRUE(scored->AllRight(kCentroidTolM, kMinIoU)) << scored->Line(file);
}

// How far (m, in 3-D) a found mark lies from the nearest true one.
double DistanceToNearestTrueMark(const world::Snapshot& truth, const Eigen::Vector3d& m) {
  double best = INFINITY;
  for (const auto& solid : truth.solids)
    for (const auto& tm : solid.top_marks)
      best = std::min(
          best,
          (solid.world_T_body * Eigen::Vector3d(tm.x(), tm.y(), solid.shape.Height()) - m).norm());
  return best;
}

TEST(ScanTest, EveryReferenceSceneGivesTheRightInitialGraph) {
  const std::filesystem::path dir = std::filesystem::path(HV_SHARED_DIR) / "scenes";
  if (!std::filesystem::exists(dir)) GTEST_SKIP();
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const scene::Scene s = scene::LoadSceneFile(e.path().string());
    devices::EmulatedRig rig(s);
    const auto out = Scan(rig, s.name);
    ASSERT_TRUE(out.ok()) << e.path() << ": " << out.error;
    const auto score = hv::testing::ScoreScan(s, rig.TruthForEvaluation(), *out.value);
    std::printf("%s\n", score.Line(s.name).c_str());
    EXPECT_TRUE(score.AllRight(kCentroidTolM, kMinIoU)) << score.Line(s.name);
    EXPECT_FALSE(out.value->model.complete);
    for (const auto& a : out.value->model.arcs) {
      if (a.kind == model::ArcKind::kSupport) {
        EXPECT_EQ(a.constraint.type, ConstraintType::kUnknown);
      }
    }
    EXPECT_NO_THROW(model::ParseModel(model::ModelToJsonText(out.value->model), "scan"));
  }
}

TEST(ScanTest, MarksOnEachTopAreFound) {
  const std::string path = std::string(HV_SHARED_DIR) + "/scenes/stacked-blocks.json";
  if (!std::filesystem::exists(path)) GTEST_SKIP();
  const scene::Scene s = scene::LoadSceneFile(path);
  devices::EmulatedRig rig(s);
  const auto out = Scan(rig, s.name);
  ASSERT_TRUE(out.ok()) << out.error;
  const auto truth = rig.TruthForEvaluation();
  for (const auto& node : out.value->model.nodes) {
    if (node.kind != model::NodeKind::kObject) continue;
    EXPECT_EQ(node.markers.size(), 4u) << node.id;
    // Each found mark lies within 1 mm of a true mark (camera 1 m up, ~0.65 mm per pixel).
    for (const auto& m : node.markers) {
      const double best = DistanceToNearestTrueMark(truth, m);
      EXPECT_LT(best, 0.001) << node.id;
    }
  }
}

// A carving hull reaches past its object, so a mark beside a taller object
// can lie inside the taller one's hull, and it was taken as the taller one's
// (random-29: two marks of a low box flush against a taller box; the two
// boxes moved differently, and the taller was split in two by the
// difference). The top view's returns under a mark say which top it is on.
TEST(ScanTest, AMarkGoesToTheTopThatTheRangeImageSaysItLiesOn) {
  const scene::Scene s = scene::LoadSceneFile(std::string(HV_TEST_DATA_DIR) +
                                              "/random-29-carrier-marks-in-its-childs-hull.json");
  devices::EmulatedRig rig(s);
  const auto out = Scan(rig, s.name);
  ASSERT_TRUE(out.ok()) << out.error;
  const auto truth = rig.TruthForEvaluation();
  std::size_t marks = 0, true_marks = 0;
  for (const auto& solid : truth.solids) true_marks += solid.top_marks.size();
  for (const auto& node : out.value->model.nodes) {
    if (node.kind != model::NodeKind::kObject) continue;
    for (const auto& m : node.markers) {
      ++marks;
      // Within 1 mm in 3-D of a true mark: a mark put on the wrong top is
      // off by that top's height above the right one (here 20 mm).
      const double best = DistanceToNearestTrueMark(truth, m);
      EXPECT_LT(best, 0.001) << node.id << " mark at " << m.transpose();
    }
  }
  EXPECT_EQ(marks, true_marks);
}

// How far (m) a polygon's vertices reach outside an axis-aligned rectangle.
double ReachOutside(const Polygon2& poly, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  double worst = 0;
  for (const Eigen::Vector2d& v : poly)
    worst = std::max(worst, (v - v.cwiseMax(lo).cwiseMin(hi)).norm());
  return worst;
}

// A low box flush against a taller one: the carving leaves the lower slices
// of the taller a voxel or two wider than its upper ones, and those cells
// once stayed with the low box, whose footprint then covered both (random-36:
// the planner pushed into empty space and called the box fixed). Each scanned
// footprint must keep within two voxels (4.7 mm) of its own box, both ways
// round, along x and along y.
TEST(ScanTest, ALowBoxFlushAgainstATallerOneKeepsItsOwnFootprint) {
  struct Pair {
    Eigen::Vector3d tall, low;  // sizes
    bool low_on_the_right;
    bool along_y;
  };
  const Pair pairs[] = {{{0.0875, 0.0318, 0.0243}, {0.0473, 0.0318, 0.0153}, true, false},
                        {{0.0615, 0.0327, 0.0461}, {0.0223, 0.0327, 0.0280}, true, false},
                        {{0.0500, 0.0400, 0.0400}, {0.0600, 0.0400, 0.0200}, false, false},
                        {{0.0800, 0.0350, 0.0300}, {0.0450, 0.0350, 0.0150}, true, true}};
  for (const Pair& pair : pairs) {
    scene::Scene s = scene::DefaultScene();
    s.name = "flush-pair";
    s.objects.resize(2);
    const double side = pair.low_on_the_right ? 1.0 : -1.0;
    const double x_tall = 0.05, x_low = x_tall + side * 0.5 * (pair.tall.x() + pair.low.x());
    const std::pair<Eigen::Vector3d, double> boxes[] = {{pair.tall, x_tall}, {pair.low, x_low}};
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> rects;
    for (int i = 0; i < 2; ++i) {
      scene::SceneObject& o = s.objects[i];
      o.id = i == 0 ? "tall" : "low";
      o.on = scene::kFloorId;
      Eigen::Vector2d centre(boxes[i].second, -0.1), half = boxes[i].first.head<2>() / 2;
      if (pair.along_y) centre = Eigen::Vector2d(-0.1, centre.x()), std::swap(half.x(), half.y());
      o.shape = pair.along_y
                    ? scene::Shape::Box(boxes[i].first.y(), boxes[i].first.x(), boxes[i].first.z())
                    : scene::Shape::Box(boxes[i].first.x(), boxes[i].first.y(), boxes[i].first.z());
      o.pose = {centre.x(), centre.y(), 0.0};
      o.mass = 0.2;
      o.constraint = {};
      rects.emplace_back(centre - half, centre + half);
    }
    devices::EmulatedRig rig(s);
    const auto out = Scan(rig, s.name);
    ASSERT_TRUE(out.ok()) << out.error;
    int objects = 0;
    for (const auto& node : out.value->model.nodes) {
      if (node.kind != model::NodeKind::kObject) continue;
      ++objects;
      // Its box: the one whose centre is nearer.
      const Eigen::Vector2d c = node.centroid.head<2>();
      const int i = (c - 0.5 * (rects[0].first + rects[0].second)).norm() <
                            (c - 0.5 * (rects[1].first + rects[1].second)).norm()
                        ? 0
                        : 1;
      const double reach = ReachOutside(node.footprint, rects[i].first, rects[i].second);
      std::printf("%s %s along %s: footprint reaches %.1f mm outside its box\n",
                  s.objects[i].id.c_str(), pair.low_on_the_right ? "(low right)" : "(low left)",
                  pair.along_y ? "y" : "x", reach * 1e3);
      EXPECT_LT(reach, 2 * kVoxelM) << s.objects[i].id;
    }
    EXPECT_EQ(objects, 2);
  }
}

// random-6, kept as the generator made it: boxes of 39.5 and 35.3 mm flush
// along a 96 mm side, less than two voxels apart in height, were one part in
// the volume at 1x and 3x noise (4 objects for 5). The top view's range image
// shows the step and the part is split along it (decompose/top_steps.h).
TEST(ScanTest, FlushBoxesALittleDifferentInHeightAreSplitByTheTopView) {
  for (const double noise : {1.0, 3.0}) {
    scene::Scene s =
        scene::LoadSceneFile(std::string(HV_TEST_DATA_DIR) + "/random-6-flush-step.json");
    s.devices.range_sensor.noise_m *= noise;
    s.devices.camera.noise_dn *= noise;
    devices::EmulatedRig rig(s);
    const auto out = Scan(rig, s.name);
    ASSERT_TRUE(out.ok()) << out.error;
    const auto score = hv::testing::ScoreScan(s, rig.TruthForEvaluation(), *out.value);
    std::printf("noise x%.0f: %s\n", noise, score.Line(s.name).c_str());
    ExpectEveryObjectFoundAndPlaced(score, s.name);
    ASSERT_EQ(out.value->top_steps.size(), 1u);
    EXPECT_NEAR(out.value->top_steps[0].high_m - out.value->top_steps[0].low_m, 0.0042, 0.001);
  }
}

// Kept as the generator made them, at 3x noise. random-146: boxes 37.0 and
// 40.1 mm tall flush along a 66 mm side; the range noise, 0.9 mm, spread
// each level more than a quarter of the 3.1 mm step, and they stayed one part
// (median heights spread less). random-109: a box 26 mm wide and 45.3 mm tall,
// flush beside one 41.4 mm tall, is a part of its own, but the lower box's
// hull reached over its top, and once levels were judged on median heights,
// its top was taken for a higher level of the lower box: a third box. A
// neighbour's top is no level of another part. (random-146's largest
// centroid error, 4.3 mm, is another pair's: a low box flush with a taller
// one keeps some of its edge.)
TEST(ScanTest, AStepOfThreeMillimetresAtThreeTimesTheNoiseSplitsOnlyTheBoxesItParts) {
  const char* flush = "random-146-flush-boxes-3-mm-apart-3x-noise.json";
  const auto split = ScoreDataScene(flush);
  ASSERT_TRUE(split);
  ExpectEveryObjectFoundAndPlaced(*split, flush, 0.005);
  const char* name = "random-109-box-beside-a-taller-flush-one-3x-noise.json";
  ExpectDataSceneFoundAndPlaced(name);
}

// A taller box flush beside a low one whose top the carving left ragged:
// the slice pass started a part a layer thick on the low box's top, and the
// taller box, flush with that part, split from it and so stood on the low box
// (random-21: 17 mm taller, random-27: 7 mm; kept as the generator made them,
// since the pair alone, away from the other objects' shadows, scans right).
TEST(ScanTest, ATallerBoxBesideARaggedLowTopStandsOnTheFloor) {
  for (const char* name :
       {"random-21-taller-beside-ragged-top.json", "random-27-flush-pairs.json"}) {
    ExpectDataSceneFoundAndPlaced(name);
  }
}

// random-10 (kept as the generator made it): a wider cylinder on a narrower
// one. No view sees under the overhang, so the carving of the upper one's
// underside is ragged for a few slices, and higher up a grazing ray cut a gap
// through its cross-section. Each once started an object of its own: the
// scan found 11 objects for 6. Now every object is found once, on the right
// carrier.
TEST(ScanTest, AnOverhangAndAGapInACrossSectionStartNoObject) {
  ExpectDataSceneFoundAndPlaced("random-10-overhang.json");
}

// random-23 (kept as the generator made it): a box with a taller cylinder
// on it, near the table's corner. The top view, a perspective one, hides the
// floor beyond the stack (its shadow, outward), and the side views' rays
// there pass everything and return nothing. Such rays once said nothing, so
// the shadow stayed body: a ghost beside the stack that joined the box's top
// and started an object 12 mm below the real contact plane.
TEST(ScanTest, ATallStackNearACornerCastsNoGhost) {
  ExpectDataSceneAllRight("random-23-stack-near-a-corner.json");
}

// A child wider than its carrier on one side and flush with it on another
// (kept as the generator made them, at 3x noise): random-5, a box on a
// cylinder; random-4, a box across a thin box. Flush, the child looked like a
// taller neighbour standing on the floor, and took the carrier's columns
// under it: one object too few. A neighbour is body down to the floor under
// all of its cross-section; an overhang is not. The carving also joined the
// child's ragged underside to the carrier's top, and the carrier's footprint
// took in the overhang: the planner then pushed random-5's cylinder at a
// tangent and called it a rail. Its footprint must keep within two voxels of
// the true circle.
TEST(ScanTest, AChildOverhangingItsCarrierOnOneSideStandsOnIt) {
  for (const char* name : {"random-5-overhang-on-a-cylinder-3x-noise.json",
                           "random-4-overhang-on-a-box-3x-noise.json"}) {
    const scene::Scene s = scene::LoadSceneFile(std::string(HV_TEST_DATA_DIR) + "/" + name);
    devices::EmulatedRig rig(s);
    const auto out = Scan(rig, s.name);
    ASSERT_TRUE(out.ok()) << name << ": " << out.error;
    const auto score = hv::testing::ScoreScan(s, rig.TruthForEvaluation(), *out.value);
    std::printf("%s\n", score.Line(s.name).c_str());
    EXPECT_EQ(score.found_objects, score.expected_objects) << name;
    EXPECT_EQ(score.matched, score.expected_objects) << name;
    EXPECT_EQ(score.parents_right, score.expected_objects) << name;
    EXPECT_TRUE(score.adjacency_right && score.free_arcs_right) << name;
    EXPECT_LT(score.max_centroid_error_m, 0.003) << name;
    const scene::SceneObject& carrier = s.objects[0];
    if (carrier.shape.type != scene::Shape::Type::kCylinder) continue;
    const Eigen::Vector2d centre(carrier.pose.x, carrier.pose.y);
    for (const auto& node : out.value->model.nodes) {
      if (node.kind != model::NodeKind::kObject || node.bbox_min.z() > kVoxelM) continue;
      double reach = 0;
      for (const Eigen::Vector2d& v : node.footprint)
        reach = std::max(reach, (v - centre).norm() - carrier.shape.radius);
      std::printf("%s: the carrier's footprint reaches %.1f mm outside its circle\n", name,
                  reach * 1e3);
      EXPECT_LT(reach, 2 * kVoxelM) << name;
    }
  }
}

// random-39 at 3x (its cylinder and the box on it): a box 45 x 56 mm on a
// cylinder 62 mm across. The carving rounds the cylinder's top slice, so the
// box's cross-section matched that shrunken slice to within the band, and the
// box was taken as the cylinder going on: one object for two. It is compared
// with the cylinder's outline a few slices down too.
TEST(ScanTest, AChildNearlyAsWideAsItsCarriersRaggedTopIsAnObjectOfItsOwn) {
  const char* name = "random-39-box-on-a-cylinder-nearly-as-wide-3x-noise.json";
  ExpectDataSceneFoundAndPlaced(name);
}

// random-35 (kept as the generator made it): a cylinder 44 mm across on a box
// 32 mm wide. No view saw under the cylinder's overhang past its neighbours,
// so the carving left body there down to the floor, and the cylinder looked
// flush with the box: a taller neighbour, which took the box's columns and
// left it a rim 5 mm wide. What a taller neighbour would leave only a rim of
// a real object, it stands on.
TEST(ScanTest, AChildWhoseShadowMakesItLookFlushStandsOnItsCarrier) {
  const scene::Scene s = scene::LoadSceneFile(std::string(HV_TEST_DATA_DIR) +
                                              "/random-35-cylinder-on-a-narrower-box.json");
  devices::EmulatedRig rig(s);
  const auto out = Scan(rig, s.name);
  ASSERT_TRUE(out.ok()) << out.error;
  const auto score = hv::testing::ScoreScan(s, rig.TruthForEvaluation(), *out.value);
  std::printf("%s\n", score.Line(s.name).c_str());
  EXPECT_EQ(score.found_objects, score.expected_objects);
  EXPECT_EQ(score.matched, score.expected_objects);
  EXPECT_EQ(score.parents_right, score.expected_objects);
  EXPECT_TRUE(score.adjacency_right && score.free_arcs_right);
  // The cylinder's node holds the cylinder only, not the box's columns under
  // it. (The scene's largest centroid error, 6 mm, is another pair's: a low
  // box flush with a taller one keeps some of its edge.)
  const scene::SceneObject& cylinder = s.objects[3];
  ASSERT_EQ(cylinder.shape.type, scene::Shape::Type::kCylinder);
  const Eigen::Vector3d truth(cylinder.pose.x, cylinder.pose.y,
                              s.objects[2].shape.box_size.z() + 0.5 * cylinder.shape.Height());
  double nearest = 1.0;
  for (const auto& node : out.value->model.nodes)
    if (node.kind == model::NodeKind::kObject)
      nearest = std::min(nearest, (node.centroid - truth).norm());
  std::printf("the cylinder's node is centred %.1f mm from the cylinder\n", nearest * 1e3);
  EXPECT_LT(nearest, 0.003);
}

// random-230 (kept as the generator made it): a cylinder 52 mm across and
// 72 mm tall with a box on it. Two slices of it, 26 to 30 mm up, carry a
// ghost 16 mm out from its side (space no view saw), so the cross-section
// there was wider than the cylinder below and began an object that stood on
// it: one object too many, the box on the wrong carrier. Two slices higher
// the ghost is gone and the cylinder has its outline again.
TEST(ScanTest, AGhostOnATallCylindersSideStartsNoObject) {
  const char* name = "random-230-ghost-spur-on-a-tall-cylinder.json";
  ExpectDataSceneAllRight(name);
}

// random-84 (kept as the generator made it): a disc 48 mm across and 12 mm
// tall on a cylinder 42 mm across, 6 mm off its centre: it overhangs by a
// crescent, 8 mm at most. It is wider two slices up as well, so it is an
// object of its own, not a ghost on the cylinder's side (the test above).
TEST(ScanTest, AChildOverhangingByACrescentIsNotTakenForAGhost) {
  const char* name = "random-84-cylinder-a-crescent-over-its-carrier.json";
  ExpectDataSceneFoundAndPlaced(name);
}

// Kept as the generator made them: random-216, a cylinder 40 mm across and
// 35 mm tall on a box; random-214, a box 46 x 48 mm and 40 mm tall on a box.
// The carving leaves a child's lowest slices wider than the rest: the
// carrier's top, which the side views meet at grazing angles, keeps a band
// of body beside the child. That foot, 9 mm tall, was taken for an object of
// its own and the rest of the child for one standing on it.
TEST(ScanTest, AChildsWideFootIsNotAnObjectUnderIt) {
  for (const char* name : {"random-216-cylinder-on-a-box-with-a-wide-foot.json",
                           "random-214-box-on-a-box-with-a-wide-foot.json"}) {
    ExpectDataSceneFoundAndPlaced(name);
  }
}

// random-224 (kept as the generator made it): a box on a cylinder. The
// box's first slice holds the cylinder's ragged top too; compared three
// slices up with that slice as the outline it stands on, the box looked
// narrower than itself and was split in two at 49 mm. An object's own first
// slice is not its outline.
TEST(ScanTest, AChildIsNotSplitAboveItsRaggedFirstSlice) {
  const char* name = "random-224-box-on-a-cylinder-above-its-ragged-first-slice.json";
  ExpectDataSceneAllRight(name);
}

// Kept as the generator made them, at 3x noise. Where a child begins on its
// carrier, the carrier's top edge beside it is ragged, and a piece of that
// edge a few slices tall, flush with the outline below, was taken for a
// taller neighbour: it took the carrier's columns under it down to the floor,
// one object too many (random-59: 18 cells beside a cylinder's child;
// random-117: 37 cells beside a child that overhangs its carrier). A
// neighbour's cross-section where it splits is an object's, a square five
// voxels on a side at least (the generator's thinnest neighbour is 20 mm,
// 8.5 voxels); these held none.
TEST(ScanTest, ARaggedRimBesideAChildIsNoTallerNeighbour) {
  for (const char* name : {"random-59-rim-beside-a-childs-foot-3x-noise.json",
                           "random-117-rim-beside-an-overhanging-child-3x-noise.json"}) {
    ExpectDataSceneFoundAndPlaced(name);
  }
}

// Kept as the generator made them, at 3x noise. A child whose first slice
// is a part of its own (it holds the carrier's ragged top) is a taller
// neighbour beside the carrier when flush with the carrier's outline too.
// random-76, a box on a wider cylinder: against the cylinder's shrunk top
// slice 51% of its boundary was flush, 31% two slices down; the outline is
// taken three slices down. random-424, a cylinder on a box as wide as it:
// flush with both long sides, but the box goes on beyond it on two sides, so
// it stands on the box, not beside it. (random-76 also holds a rim, as above:
// 6 cells of the box's own ragged top. random-424's largest centroid error,
// 3.5 mm, is its flush pair's: a low box beside a taller one keeps some of
// its edge, as in random-146.)
TEST(ScanTest, AChildFlushWithItsCarrierHereAndThereStandsOnIt) {
  ExpectDataSceneFoundAndPlaced("random-76-box-on-a-wider-cylinder-3x-noise.json");
  const char* as_wide = "random-424-cylinder-on-a-box-as-wide-as-it-3x-noise.json";
  const auto on_box = ScoreDataScene(as_wide);
  ASSERT_TRUE(on_box);
  ExpectEveryObjectFoundAndPlaced(*on_box, as_wide, 0.004);
}

TEST(ScanTest, AChildIsJudgedFlushWithItsCarrierBelowTheCarriersRaggedTop) {
  // A box on a cylinder it nearly covers (random-466: 48 x 35 mm on 60 mm
  // across) or overhangs (random-719: 51 x 50 mm on 60 mm). Judged against
  // the cylinder's top slice, which the carving leaves ragged and shrunk,
  // the box's first slice looked flush with it, and the box stood beside
  // the cylinder on the floor: one object unmatched, the adjacency wrong.
  // Three slices down the cylinder has its outline.
  ExpectDataSceneFoundAndPlaced("random-466-box-on-a-cylinder-its-corners-reach.json");
  ExpectDataSceneFoundAndPlaced("random-719-box-overhanging-a-narrower-cylinder.json");
}

TEST(ScanTest, AllInvalidRangeImagesFailWithAReason) {
  scene::Scene s = scene::DefaultScene();
  s.devices.range_sensor.dropout = 1.0;
  devices::EmulatedRig rig(s);
  const auto out = Scan(rig, s.name);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error.find("no valid pixel"), std::string::npos) << out.error;
}

// Objects spread to the table's four corners: the side views the field of
// view asks for stand 1.3 m from the table centre, beyond the arm's 1.2 m
// (random-103 at 3x noise failed so: "sensor pose ... is out of reach"). They
// are brought in to within reach, the progress says so, and every box is
// still found where it is.
TEST(ScanTest, ObjectsAtTheTableCornersAreScannedWithinTheArmsReach) {
  scene::Scene s = scene::DefaultScene();
  s.name = "corners";
  s.objects.resize(4);
  for (int i = 0; i < 4; ++i) {
    scene::SceneObject& o = s.objects[i];
    o.id = "box" + std::to_string(i);
    o.on = scene::kFloorId;
    o.shape = scene::Shape::Box(0.04, 0.04, 0.03 + 0.01 * i);
    o.pose = {i % 2 ? 0.25 : -0.25, i / 2 ? 0.25 : -0.25, 0.3 * i};
    o.mass = 0.2;
    o.constraint = {};
  }
  devices::EmulatedRig rig(s);
  std::vector<std::string> stages;
  const auto out = RunScan({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, {},
                           [&](double, const std::string& stage) { stages.push_back(stage); });
  ASSERT_TRUE(out.ok()) << out.error;
  int brought_in = 0;
  for (const auto& st : stages) brought_in += st.find("nearer to stay within") != std::string::npos;
  EXPECT_GT(brought_in, 0);
  const auto score = hv::testing::ScoreScan(s, rig.TruthForEvaluation(), *out.value);
  std::printf("%s\n", score.Line(s.name).c_str());
  ExpectEveryObjectFoundAndPlaced(score, s.name);
}

// Bad options are refused by name before the sensor moves: the robot has
// spent no time.
TEST(ScanTest, BadOptionsAreRefusedByNameBeforeAnyDeviceMoves) {
  struct Case {
    std::function<void(ScanJobOptions*)> spoil;
    const char* named;
  };
  const Case cases[] = {
      {[](ScanJobOptions* o) { o->scan.marks.min_peak_contrast_dn = 300; },
       "marks: min_peak_contrast_dn"},
      {[](ScanJobOptions* o) { o->scan.marks.min_area_ratio = 1.2; }, "marks: min_area_ratio"},
      {[](ScanJobOptions* o) { o->scan.top_steps.min_step_m = 0; }, "top step min_step_m"},
      {[](ScanJobOptions* o) { o->scan.decompose.min_object_voxels = 0; },
       "decompose: min_object_voxels"},
      {[](ScanJobOptions* o) { o->scan.mark_on_top_margin_m = -1; }, "mark_on_top_margin_m"},
      {[](ScanJobOptions* o) { o->max_captures_per_view = 0; }, "max_captures_per_view"},
  };
  for (const Case& c : cases) {
    scene::Scene s = scene::DefaultScene();
    devices::EmulatedRig rig(s);
    ScanJobOptions o;
    c.spoil(&o);
    const auto out = RunScan({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, o);
    ASSERT_FALSE(out.ok()) << c.named;
    EXPECT_NE(out.error.find(c.named), std::string::npos) << out.error;
    EXPECT_EQ(rig.robot_time_s(), 0.0) << c.named;
  }
}

TEST(ScanTest, AFailingSensorIsReportedWithTheView) {
  scene::Scene s = scene::DefaultScene();
  s.devices.faults.range_sensor_timeout = true;
  devices::EmulatedRig rig(s);
  const auto out = Scan(rig, s.name);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error.find("top view"), std::string::npos) << out.error;
  EXPECT_NE(out.error.find("timeout"), std::string::npos) << out.error;
}

TEST(ScanTest, AViewWithNothingOnTheTableFails) {
  scene::Scene s = scene::DefaultScene();
  // A sheet of paper: nothing stands above the floor clearance.
  s.objects = {s.objects[2]};
  s.objects[0].shape = scene::Shape::Box(0.2, 0.1, 0.001);
  devices::EmulatedRig rig(s);
  const auto out = Scan(rig, s.name);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error.find("sees no object"), std::string::npos) << out.error;
  EXPECT_FALSE(scan::ComputeScan({}, "x").ok());
}

}  // namespace
}  // namespace hv::jobs
