// hvctl's offline checks against the command-line contract: every reference
// scene passes; every broken file in tests/data fails with exit 2 and the one
// message its case names (file, JSON path, rule).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/support/process.h"

namespace hv {
namespace {

namespace fs = std::filesystem;
using hv::testing::BinPath;
using hv::testing::RunCommand;

constexpr int kExitInvalid = 2;

struct Case {
  std::string file;
  std::string expected;
};

std::vector<Case> ReadCases(const fs::path& dir) {
  std::vector<Case> cases;
  std::ifstream in(dir / "cases.tsv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    cases.push_back({line.substr(0, tab), line.substr(tab + 1)});
  }
  return cases;
}

void ExpectAllRejected(const std::string& kind, const fs::path& dir) {
  const auto cases = ReadCases(dir);
  ASSERT_FALSE(cases.empty()) << dir;
  for (const auto& c : cases) {
    const std::string path = (dir / c.file).string();
    const auto r = RunCommand({BinPath("hvctl"), kind, "check", path});
    SCOPED_TRACE(c.file);
    EXPECT_EQ(r.exit_code, kExitInvalid);
    EXPECT_EQ(r.out, "");
    std::string expected = path + ": " + c.expected;
    if (!expected.empty() && expected.back() == '*') {
      expected.pop_back();
      EXPECT_EQ(r.err.rfind(expected, 0), 0u) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
    } else {
      EXPECT_EQ(r.err, expected + "\n");
    }
  }
}

TEST(HvctlCheckTest, EveryReferenceSceneIsOk) {
  const fs::path dir = fs::path(HV_SHARED_DIR) / "scenes";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no ../shared/scenes";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    const auto r = RunCommand({BinPath("hvctl"), "scene", "check", e.path().string()});
    EXPECT_EQ(r.exit_code, 0) << e.path() << ": " << r.err;
    EXPECT_EQ(r.out, "ok\n");
    ++n;
  }
  EXPECT_GE(n, 8);
}

TEST(HvctlCheckTest, EveryBrokenSceneFailsWithItsMessage) {
  ExpectAllRejected("scene", fs::path(HV_TEST_DATA_DIR) / "bad-scenes");
}

TEST(HvctlCheckTest, EveryBrokenModelFailsWithItsMessage) {
  ExpectAllRejected("model", fs::path(HV_TEST_DATA_DIR) / "bad-models");
}

TEST(HvctlCheckTest, SpecExampleModelWithoutEllipsesIsOk) {
  // The base of the broken-model cases is the spec's example, completed.
  const fs::path dir = fs::path(HV_TEST_DATA_DIR) / "models";
  const auto r =
      RunCommand({BinPath("hvctl"), "model", "check", (dir / "cup-and-saucer.json").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "ok\n");
}

TEST(HvctlCheckTest, MissingFileIsExit2NamingIt) {
  const auto r = RunCommand({BinPath("hvctl"), "scene", "check", "/nonexistent/scene.json"});
  EXPECT_EQ(r.exit_code, kExitInvalid);
  EXPECT_EQ(r.err.rfind("/nonexistent/scene.json: ", 0), 0u) << r.err;
}

TEST(HvctlCheckTest, UsageErrorsAreExit2) {
  EXPECT_EQ(RunCommand({BinPath("hvctl")}).exit_code, kExitInvalid);
  EXPECT_EQ(RunCommand({BinPath("hvctl"), "scene", "check"}).exit_code, kExitInvalid);
  EXPECT_EQ(RunCommand({BinPath("hvctl"), "--domain", "-4", "scene", "check", "x"}).exit_code,
            kExitInvalid);
  EXPECT_EQ(RunCommand({BinPath("hvctl"), "--help"}).exit_code, 0);
}

TEST(HvctlCheckTest, DefaultSceneIsPrintedAndPassesCheck) {
  const auto printed = RunCommand({BinPath("hvctl"), "scene", "default"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  const fs::path f =
      fs::temp_directory_path() / ("hvctl_default_" + std::to_string(::getpid()) + ".json");
  std::ofstream(f) << printed.out;
  const auto r = RunCommand({BinPath("hvctl"), "scene", "check", f.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  fs::remove(f);
}

TEST(HvctlCheckTest, UnknownFieldsWarnButPass) {
  const fs::path dir = fs::temp_directory_path() / "hvctl_check_test";
  fs::create_directories(dir);
  const fs::path f = dir / "extra.json";
  std::ofstream(f) << R"({"format": "hv-scene/1", "name": "extra", "comment": "hi",
    "floor": {"size": [0.6, 0.6], "friction": 0.5},
    "objects": [{"id": "b", "shape": {"type": "box", "size": [0.1, 0.1, 0.1]}, "on": "floor",
                 "pose": {"x": 0, "y": 0}, "mass": 1}]})";
  const auto r = RunCommand({BinPath("hvctl"), "scene", "check", f.string()});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, "ok\n");
  EXPECT_EQ(r.err, "warning: " + f.string() + ": /comment: unknown field, ignored\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hv
