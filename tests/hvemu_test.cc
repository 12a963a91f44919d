// hvemu capture against the command-line contract.
#include <filesystem>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "devices/io/images.h"
#include "tests/support/process.h"

namespace hv {
namespace {

namespace fs = std::filesystem;
using hv::testing::BinPath;
using hv::testing::RunCommand;

TEST(HvemuTest, CaptureWritesRangePngPreviewAndOneJsonLine) {
  const fs::path scene = fs::path(HV_SHARED_DIR) / "scenes" / "desk.json";
  if (!fs::exists(scene)) GTEST_SKIP() << "no ../shared/scenes";
  const fs::path out = fs::temp_directory_path() / ("hvemu_test_" + std::to_string(::getpid()));
  const auto r = RunCommand(
      {BinPath("hvemu"), scene.string(), "capture", "--view", "front", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto line = nlohmann::json::parse(r.out);
  EXPECT_EQ(line["view"], "front");
  EXPECT_EQ(line["intrinsics"]["width"], 512);
  EXPECT_EQ(line["intrinsics"]["height"], 242);
  EXPECT_EQ(line["world_T_sensor"]["translation"][0], 0.6);
  devices::RangeImage img;
  devices::ReadRangePng((out / "range-front.png").string(), &img);
  EXPECT_EQ(img.intrinsics.width, 512);
  EXPECT_NEAR(img.ReturnFraction(), line["return_fraction"].get<double>(), 1e-12);
  EXPECT_TRUE(fs::exists(out / "range-front-preview.png"));
  fs::remove_all(out);
}

TEST(HvemuTest, CaptureAlsoWritesTheCameraFrame) {
  const fs::path scene = fs::path(HV_SHARED_DIR) / "scenes" / "single-block.json";
  if (!fs::exists(scene)) GTEST_SKIP() << "no ../shared/scenes";
  const fs::path out = fs::temp_directory_path() / ("hvemu_cam_" + std::to_string(::getpid()));
  const auto r = RunCommand({BinPath("hvemu"), scene.string(), "capture", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto line = nlohmann::json::parse(r.out);
  devices::CameraFrame frame;
  devices::ReadCameraPng(line["camera_frame"].get<std::string>(), &frame);
  EXPECT_EQ(frame.intrinsics.width, 1280);
  EXPECT_EQ(frame.intrinsics.height, 960);
  EXPECT_EQ(line["camera_intrinsics"]["width"], 1280);
  fs::remove_all(out);
}

TEST(HvemuTest, PushPrintsTheTrueMotionOfEveryObject) {
  const fs::path scene = fs::path(HV_SHARED_DIR) / "scenes" / "two-blocks.json";
  if (!fs::exists(scene)) GTEST_SKIP() << "no ../shared/scenes";
  const fs::path frames = fs::temp_directory_path() / ("hvemu_push_" + std::to_string(::getpid()));
  const auto r =
      RunCommand({BinPath("hvemu"), scene.string(), "push", "left", "--point", "-0.1,0,0.02",
                  "--direction", "1,0", "--distance", "0.01", "--frames", frames.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto line = nlohmann::json::parse(r.out);
  ASSERT_EQ(line["objects"].size(), 2u);
  EXPECT_EQ(line["objects"][0]["id"], "left");
  EXPECT_NEAR(line["objects"][0]["t"][0].get<double>(), 0.01, 0.001);
  EXPECT_NEAR(line["objects"][1]["t"][0].get<double>(), 0.01, 0.001)
      << "the neighbour is pushed along";
  EXPECT_EQ(line["blocked"], false);
  EXPECT_GT(line["peak_force_n"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(frames / "camera-000.png"));
  fs::remove_all(frames);
}

TEST(HvemuTest, PushErrorsAreClear) {
  const fs::path scene = fs::path(HV_SHARED_DIR) / "scenes" / "single-block.json";
  if (!fs::exists(scene)) GTEST_SKIP() << "no ../shared/scenes";
  const auto unknown = RunCommand({BinPath("hvemu"), scene.string(), "push", "shelf", "--point",
                                   "-0.1,0,0.02", "--direction", "1,0"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("\"shelf\" names no object"), std::string::npos) << unknown.err;
  const auto inside = RunCommand({BinPath("hvemu"), scene.string(), "push", "block", "--point",
                                  "0,0,0.02", "--direction", "1,0"});
  EXPECT_EQ(inside.exit_code, 1);
  EXPECT_NE(inside.err.find("start outside every object"), std::string::npos) << inside.err;
  const auto nan = RunCommand({BinPath("hvemu"), scene.string(), "push", "block", "--point",
                               "-0.1,0,0.02", "--direction", "nan,0"});
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.err.find("--direction must be two finite numbers"), std::string::npos) << nan.err;
  const auto missing =
      RunCommand({BinPath("hvemu"), scene.string(), "push", "block", "--direction", "1,0"});
  EXPECT_EQ(missing.exit_code, 2) << "--point is required";
}

TEST(HvemuTest, BadSceneIsExit2NamingTheFile) {
  const fs::path bad = fs::path(HV_TEST_DATA_DIR) / "bad-scenes" / "on-unknown.json";
  const auto r = RunCommand({BinPath("hvemu"), bad.string(), "capture"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, bad.string() + ": /objects/1/on: \"shelf\" names no object\n");
}

TEST(HvemuTest, UnknownViewIsAUsageError) {
  const fs::path scene = fs::path(HV_TEST_DATA_DIR) / "models" / "cup-and-saucer.json";
  EXPECT_EQ(RunCommand({BinPath("hvemu"), scene.string(), "capture", "--view", "below"}).exit_code,
            2);
}

}  // namespace
}  // namespace hv
