// The emulated cell as the pipeline will use it: devices that share one
// simulated tabletop, faults from the scene file or at run time.
#include "devices/rig/emulated_rig.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "devices/scene/scene_json.h"

namespace hv::devices {
namespace {

constexpr double kMarkDarkDn = 80;  // marks are painted at ~20 DN on ~200 DN tops

scene::Scene Load(const std::string& name) {
  return scene::LoadSceneFile(std::string(HV_SHARED_DIR) + "/scenes/" + name);
}

bool SharedScenes() {
  return std::filesystem::exists(std::string(HV_SHARED_DIR) + "/scenes/single-block.json");
}

TEST(RigTest, FramesDuringAPushShowTheMarksMoving) {
  if (!SharedScenes()) GTEST_SKIP();
  EmulatedRig rig(Load("single-block.json"));
  const world::Snapshot before = rig.TruthForEvaluation();
  PushRequest r;
  r.start = {-0.1, 0.0, 0.02};
  const auto w = rig.PushAndWatch(r, 0.1);
  ASSERT_TRUE(w.ok()) << w.error;
  EXPECT_GE(w.value->frames.size(), 10u);
  EXPECT_EQ(w.value->frames.front().t_s, 0.0);
  EXPECT_FALSE(w.value->push.blocked);
  const world::Solid& b = before.solids[0];
  const Eigen::Vector2d m = b.top_marks[0];
  const Eigen::Vector3d mark_world =
      b.world_T_body * Eigen::Vector3d(m.x(), m.y(), b.shape.Height());
  const CameraFrame& first = w.value->frames.front();
  const CameraFrame& last = w.value->frames.back();
  const Eigen::Vector2d px = first.Project(mark_world);
  EXPECT_LT(first.At(static_cast<int>(px.x()), static_cast<int>(px.y())), kMarkDarkDn);
  EXPECT_GT(last.At(static_cast<int>(px.x()), static_cast<int>(px.y())), kMarkDarkDn)
      << "the mark has moved on";
  const world::Snapshot after = rig.TruthForEvaluation();
  const Eigen::Vector3d moved =
      after.solids[0].world_T_body * Eigen::Vector3d(m.x(), m.y(), b.shape.Height());
  const Eigen::Vector2d px2 = last.Project(moved);
  EXPECT_LT(last.At(static_cast<int>(px2.x()), static_cast<int>(px2.y())), kMarkDarkDn)
      << "and is seen where it went";
}

TEST(RigTest, RangeSensorSeesThePushedScene) {
  if (!SharedScenes()) GTEST_SKIP();
  EmulatedRig rig(Load("single-block.json"));
  const auto pose = *StandardViewpoint("top");
  ASSERT_TRUE(rig.manipulator().MoveSensorTo(pose).ok());
  const RangeImage before = *rig.range_sensor().Capture(pose).value;
  PushRequest r;
  r.start = {-0.1, 0.0, 0.02};
  ASSERT_TRUE(rig.manipulator().Push(r, 0.0, nullptr).ok());
  const RangeImage after = *rig.range_sensor().Capture(pose).value;
  std::size_t changed = 0;
  for (std::size_t i = 0; i < before.depth_m.size(); ++i)
    changed += std::abs(before.depth_m[i] - after.depth_m[i]) > 0.01;
  EXPECT_GT(changed, 500u) << "the block's front and back edges moved by 20 mm";
}

TEST(RigTest, ManipulatorRefusesPosesOutOfReachAndCountsRobotTime) {
  if (!SharedScenes()) GTEST_SKIP();
  EmulatedRig rig(Load("single-block.json"));
  auto& arm = rig.manipulator();
  const auto far = arm.MoveSensorTo(LookAt({2.0, 0, 0.5}, {0, 0, 0}));
  EXPECT_FALSE(far.ok());
  EXPECT_NE(far.error.find("out of reach"), std::string::npos);
  const double t0 = rig.robot_time_s();
  ASSERT_TRUE(arm.MoveSensorTo(*StandardViewpoint("front")).ok());
  EXPECT_GT(rig.robot_time_s(), t0);
}

TEST(RigTest, FaultsFromTheSceneFileReachTheDevices) {
  if (!SharedScenes()) GTEST_SKIP();
  scene::Scene s = Load("single-block.json");
  s.devices.faults.camera_timeout = true;
  s.devices.faults.range_sensor_timeout = true;
  EmulatedRig rig(s);
  EXPECT_FALSE(rig.camera().Capture().ok());
  EXPECT_FALSE(rig.range_sensor().Capture(*StandardViewpoint("top")).ok());
  PushRequest r;
  r.start = {-0.1, 0.0, 0.02};
  const auto w = rig.PushAndWatch(r);
  EXPECT_FALSE(w.ok());
  EXPECT_NE(w.error.find("camera"), std::string::npos);
  // Cleared at run time, the devices answer again.
  rig.SetFaults({});
  EXPECT_TRUE(rig.camera().Capture().ok());
  scene::DeviceFaults arm_down;
  arm_down.manipulator_timeout = true;
  rig.SetFaults(arm_down);
  EXPECT_FALSE(rig.manipulator().Push(r, 0.0, nullptr).ok());
  EXPECT_FALSE(rig.manipulator().MoveSensorTo(*StandardViewpoint("top")).ok());
}

TEST(RigTest, SceneFaultsRoundTripThroughTheFile) {
  if (!SharedScenes()) GTEST_SKIP();
  scene::Scene s = Load("cup-and-saucer.json");
  s.devices.faults.occluded_marks = 0.25;
  s.devices.faults.slipping_finger = true;
  s.devices.faults.manipulator_timeout = true;
  EXPECT_EQ(scene::ParseScene(scene::SceneToJsonText(s), "faults"), s);
}

}  // namespace
}  // namespace hv::devices
