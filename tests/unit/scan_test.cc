// The scan end to end on the emulators: the initial graph of every reference
// scene is right (objects, parents, adjacency, free arcs, centroids within
// 2 mm, IoU >= 0.9), and bad observations fail with a reason.
#include "server/jobs/scan_job.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "solver/model/model_json.h"
#include "tests/support/scan_eval.h"

namespace hv::jobs {
namespace {

constexpr double kCentroidTolM = 0.002;
constexpr double kMinIoU = 0.9;

Result<scan::ScanOutput> Scan(devices::EmulatedRig& rig, const std::string& name) {
  return RunScan({rig.range_sensor(), rig.camera(), rig.manipulator()}, name);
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
      double best = INFINITY;
      for (const auto& solid : truth.solids)
        for (const auto& tm : solid.top_marks)
          best = std::min(
              best, (solid.world_T_body * Eigen::Vector3d(tm.x(), tm.y(), solid.shape.Height()) - m)
                        .norm());
      EXPECT_LT(best, 0.001) << node.id;
    }
  }
}

TEST(ScanTest, AllInvalidRangeImagesFailWithAReason) {
  scene::Scene s = scene::DefaultScene();
  s.devices.range_sensor.dropout = 1.0;
  devices::EmulatedRig rig(s);
  const auto out = Scan(rig, s.name);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error.find("no valid pixel"), std::string::npos) << out.error;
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
