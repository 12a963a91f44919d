// Carving five emulated views: the body voxels match the true volume.
#include "solver/carve/volume.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "solver/observe/viewpoints.h"
#include "tests/support/truth.h"

namespace hv::carve {
namespace {

constexpr double kMinIoU = 0.9;

std::vector<RangeImage> FiveViews(devices::EmulatedRig& rig) {
  std::vector<RangeImage> views;
  const auto top_pose = LookAt({0, 0, 0.8}, {0, 0, 0});
  views.push_back(*rig.range_sensor().Capture(top_pose).value);
  const auto plan = observe::PlanViewpoints(views[0]);
  EXPECT_TRUE(plan.ok()) << plan.error;
  if (!plan.ok()) return views;
  for (const auto& pose : plan.value->sides) {
    EXPECT_TRUE(rig.manipulator().MoveSensorTo(pose).ok());
    views.push_back(*rig.range_sensor().Capture(pose).value);
  }
  return views;
}

TEST(CarveTest, ReferenceScenesCarveToTheirTrueVolume) {
  const std::filesystem::path dir = std::filesystem::path(HV_SHARED_DIR) / "scenes";
  if (!std::filesystem::exists(dir)) GTEST_SKIP();
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const scene::Scene s = scene::LoadSceneFile(e.path().string());
    devices::EmulatedRig rig(s);
    const auto views = FiveViews(rig);
    std::vector<const RangeImage*> ptrs;
    for (const auto& v : views) ptrs.push_back(&v);
    const auto vol = CarveVolume(ptrs);
    ASSERT_TRUE(vol.ok()) << vol.error;
    const double iou = hv::testing::BodyIoU(*vol.value, rig.TruthForEvaluation());
    std::printf("%-22s iou=%.3f voxels=%dx%dx%d body=%zu unknown=%zu\n",
                e.path().filename().c_str(), iou, vol.value->nx(), vol.value->ny(), vol.value->nz(),
                vol.value->Count(Label::kBody), vol.value->Count(Label::kUnknown));
    EXPECT_GE(iou, kMinIoU) << e.path();
  }
}

}  // namespace
}  // namespace hv::carve
