// hvd --once scan|explore against the command-line contract.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "solver/model/model_json.h"
#include "tests/support/process.h"

namespace hv {
namespace {

namespace fs = std::filesystem;
using hv::testing::BinPath;
using hv::testing::RunCommand;

TEST(HvdOnceTest, ScanPrintsAValidIncompleteModelAndProgress) {
  const fs::path scene = fs::path(HV_SHARED_DIR) / "scenes" / "cup-and-saucer.json";
  if (!fs::exists(scene)) GTEST_SKIP();
  const fs::path pics = fs::temp_directory_path() / ("hvd_pics_" + std::to_string(::getpid()));
  const auto r = RunCommand(
      {BinPath("hvd"), "--scene", scene.string(), "--once", "scan", "--pictures", pics.string()},
      60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const model::Model m = model::ParseModel(r.out, "stdout");
  EXPECT_EQ(m.scene, "cup-and-saucer");
  EXPECT_FALSE(m.complete);
  EXPECT_EQ(m.nodes.size(), 4u);  // FL, FREE, saucer, cup
  EXPECT_NE(r.err.find("[scan] 100% scan done: 2 objects"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(pics / "volume-slices.png"));
  EXPECT_TRUE(fs::exists(pics / "graph.dot"));
  fs::remove_all(pics);
}

TEST(HvdOnceTest, DefaultSceneRunsWithoutArguments) {
  const auto r = RunCommand({BinPath("hvd"), "--once", "scan"}, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(model::ParseModel(r.out, "stdout").scene, "default");
}

TEST(HvdOnceTest, BadSceneIsExit2NamingTheFile) {
  const fs::path bad = fs::path(HV_TEST_DATA_DIR) / "bad-scenes" / "overlap.json";
  const auto r = RunCommand({BinPath("hvd"), "--scene", bad.string(), "--once", "scan"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind(bad.string() + ": /objects/2/pose: ", 0), 0u) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(HvdOnceTest, AFailingDeviceIsExit1WithTheReason) {
  const fs::path dir = fs::temp_directory_path() / ("hvd_fault_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path f = dir / "timeout.json";
  std::ofstream(f)
      << R"({"format": "hv-scene/1", "name": "timeout", "floor": {"size": [0.6, 0.6], "friction": 0.5},
    "objects": [{"id": "b", "shape": {"type": "box", "size": [0.1, 0.1, 0.05]}, "on": "floor",
                 "pose": {"x": 0, "y": 0}, "mass": 1}],
    "devices": {"faults": {"timeout": ["camera"]}}})";
  const auto r = RunCommand({BinPath("hvd"), "--scene", f.string(), "--once", "scan"}, 60);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("hvd: scan: camera: camera: no frame within the timeout"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.out, "") << "no model presented when the scan failed";
  fs::remove_all(dir);
}

TEST(HvdOnceTest, ExploreOfTheDefaultSceneSettlesEveryArc) {
  // The default scene: a free saucer carrying a cup on an axis, and a free block.
  const auto r = RunCommand({BinPath("hvd"), "--once", "explore"}, 120);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const model::Model m = model::ParseModel(r.out, "stdout");
  EXPECT_TRUE(m.complete) << r.out;
  int axis = 0, free = 0;
  for (const auto& a : m.arcs) {
    if (a.kind != model::ArcKind::kSupport) continue;
    EXPECT_FALSE(a.pushes.empty()) << a.child << " settled without a push";
    axis += a.constraint.type == ConstraintType::kAxis && a.parent != model::kFloorId;
    free += a.constraint.type == ConstraintType::kFree && a.parent == model::kFloorId;
  }
  EXPECT_EQ(axis, 1) << r.out;
  EXPECT_EQ(free, 2) << r.out;
  EXPECT_NE(r.err.find("[explore] 100% explore done"), std::string::npos) << r.err;
}

TEST(HvdOnceTest, ABadConfigFileIsExit2NamingTheFileAndTheField) {
  const fs::path f =
      fs::temp_directory_path() / ("hvd_cfg_" + std::to_string(::getpid()) + ".json");
  std::ofstream(f) << R"({"domain": 900})";
  const auto r = RunCommand({BinPath("hvd"), "--config", f.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, f.string() + ": /domain: must be an integer in [0, 232], got 900\n");
  std::ofstream(f) << R"({"log_format": "xml"})";
  const auto format = RunCommand({BinPath("hvd"), "--config", f.string()});
  EXPECT_EQ(format.exit_code, 2);
  EXPECT_EQ(format.err, f.string() + ": /log_format: must be \"text\" or \"json\", got \"xml\"\n");
  std::ofstream(f) << R"({"queue_limit": -1})";
  const auto queue = RunCommand({BinPath("hvd"), "--config", f.string()});
  EXPECT_EQ(queue.exit_code, 2);
  EXPECT_NE(queue.err.find("/queue_limit: must be an integer in [0, 1000], got -1"),
            std::string::npos)
      << queue.err;
  fs::remove(f);
}

TEST(HvdOnceTest, UnknownModeIsExit2) {
  EXPECT_EQ(RunCommand({BinPath("hvd"), "--once", "dance"}).exit_code, 2);
}

}  // namespace
}  // namespace hv
