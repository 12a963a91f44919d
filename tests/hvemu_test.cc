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
