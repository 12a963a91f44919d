// hvsim against the command-line contract, on a model explored by
// `hvd --once explore` (the real programs, as a user runs them).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "server/dds/service_topics.h"
#include "solver/model/model_json.h"
#include "tests/support/process.h"

namespace hv {
namespace {

namespace fs = std::filesystem;
using hv::testing::BinPath;
using hv::testing::RunCommand;

class HvsimTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("hvsim_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const auto r = RunCommand(
        {BinPath("hvd"), "--scene",
         (fs::path(HV_SHARED_DIR) / "scenes" / "single-block.json").string(), "--once", "explore"},
        120);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ofstream(dir_ / "model.json") << r.out;
    model_ = model::ParseModel(r.out, "explore");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  static std::vector<nlohmann::json> Lines(const std::string& out) {
    std::vector<nlohmann::json> lines;
    std::istringstream in(out);
    for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
    return lines;
  }
  static inline fs::path dir_;
  static inline model::Model model_;
};

TEST_F(HvsimTest, AScriptedHandDragsTheBlockAndTheOutputFollowsTheContract) {
  const model::Node* block = nullptr;
  for (const auto& n : model_.nodes)
    if (n.kind == model::NodeKind::kObject) block = &n;
  ASSERT_NE(block, nullptr);
  const double x = block->centroid.x(), y = block->centroid.y(), z = 0.5 * block->top_height;
  nlohmann::json script = {{"format", "hv-haptic/1"},
                           {"grasp_at", {x, y, z}},
                           {"path", {{0, x, y, z}, {1.0, x + 0.05, y, z}}},
                           {"stiffness", 800},
                           {"damping", 4}};
  const auto r = RunCommand({BinPath("hvsim"), "--model", (dir_ / "model.json").string(),
                             "--haptic", Write("drag.json", script.dump()), "--fast"},
                            60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 2u) << r.out;  // one object, then the hand and the loop
  EXPECT_EQ(lines[0]["object"], block->id);
  EXPECT_NEAR(lines[0]["pose"]["x"].get<double>(), x + 0.05, 0.003);
  EXPECT_NEAR(lines[0]["pose"]["y"].get<double>(), y, 0.003);
  EXPECT_GT(lines[1]["hand"]["peak_force_n"].get<double>(), 0.5);
  EXPECT_EQ(lines[1]["loop"]["steps"], 1500);  // the script's end + 0.5 s at 1 kHz
  EXPECT_EQ(lines[1]["loop"]["deadline_misses"], 0);
  EXPECT_NE(r.err.find("hand closed on " + block->id), std::string::npos) << r.err;
}

TEST_F(HvsimTest, TheRealTimeLoopIsPacedToTheClock) {
  const auto r = RunCommand({BinPath("hvsim"), "--model", (dir_ / "model.json").string(),
                             "--realtime", "--duration", "1", "--rate", "1000"},
                            30);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto loop = Lines(r.out).back()["loop"];
  EXPECT_EQ(loop["steps"], 1000);
  EXPECT_NEAR(loop["rate_hz"].get<double>(), 1000.0, 50.0);
}

TEST_F(HvsimTest, BadInputIsExit2NamingTheFileAndNoDaemonIsExit3) {
  const std::string bad =
      Write("bad.json", R"({"format": "hv-haptic/1", "grasp_at": [0, 0], "path": [[0, 0, 0, 0]]})");
  const auto r = RunCommand(
      {BinPath("hvsim"), "--model", (dir_ / "model.json").string(), "--haptic", bad}, 30);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad + ": /grasp_at"), std::string::npos) << r.err;
  const auto no_model =
      RunCommand({BinPath("hvsim"), "--model", (dir_ / "none.json").string()}, 30);
  EXPECT_EQ(no_model.exit_code, 2);
  EXPECT_NE(no_model.err.find("none.json"), std::string::npos) << no_model.err;
  // Nobody publishes on this private domain.
  setenv("CYCLONEDDS_URI", dds::LoopbackConfigXml().c_str(), 1);
  const std::string domain = std::to_string(hv::testing::ClaimDomain(200, 29));
  const auto none = RunCommand({BinPath("hvsim"), "--domain", domain, "--wait", "0.5"}, 30);
  EXPECT_EQ(none.exit_code, 3);
  EXPECT_NE(none.err.find("no model arrived on domain " + domain), std::string::npos) << none.err;
}

}  // namespace
}  // namespace hv
