// The exports of explored reference models: URDF through check_urdf
// (urdfdom), SDF through libsdformat, DOT through graphviz; each arc becomes
// the joint its constraint says.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>
#include <sdf/sdf.hh>

#include "solver/model/model_dot.h"
#include "solver/model/model_export.h"
#include "tests/support/process.h"
#include "tests/support/reference_models.h"

namespace hv {
namespace {

namespace fs = std::filesystem;

class ExportTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hv_export_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  fs::path dir_;
};

const char* UrdfJoint(ConstraintType t) {
  switch (t) {
    case ConstraintType::kFree:
    case ConstraintType::kBounded:
      return "planar";
    case ConstraintType::kRail:
      return "prismatic";
    case ConstraintType::kAxis:
      return "continuous";
    default:
      return "fixed";
  }
}

TEST_P(ExportTest, UrdfPassesCheckUrdfSdfParsesAndDotRenders) {
  const model::Model& m = testing::ExploredReference(GetParam());
  ASSERT_FALSE(m.nodes.empty());
  const std::string urdf = model::ModelToUrdf(m);
  const auto check = testing::RunCommand({"/usr/bin/check_urdf", Write("m.urdf", urdf)}, 30);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err << urdf;
  EXPECT_NE(check.out.find("root Link: FL"), std::string::npos) << check.out;

  sdf::Root root;
  const sdf::Errors errors = root.LoadSdfString(model::ModelToSdf(m));
  for (const auto& e : errors) ADD_FAILURE() << e.Message();
  ASSERT_NE(root.Model(), nullptr);
  const sdf::Model& sm = *root.Model();
  int objects = 0;
  for (const auto& a : m.arcs) {
    if (a.kind != model::ArcKind::kSupport) continue;
    ++objects;
    const std::string name = a.parent + "_to_" + a.child;
    // Each support arc is the joint of its type, in both formats.
    EXPECT_NE(
        urdf.find("<joint name=\"" + name + "\" type=\"" + UrdfJoint(a.constraint.type) + "\">"),
        std::string::npos)
        << name;
    const sdf::Joint* j = sm.JointByName(name);
    switch (a.constraint.type) {
      case ConstraintType::kFree:
      case ConstraintType::kBounded:
        EXPECT_EQ(j, nullptr) << name << ": a floating link in SDF";
        break;
      case ConstraintType::kRail:
        ASSERT_NE(j, nullptr) << name;
        EXPECT_EQ(j->Type(), sdf::JointType::PRISMATIC);
        break;
      case ConstraintType::kAxis:
        ASSERT_NE(j, nullptr) << name;
        EXPECT_EQ(j->Type(), sdf::JointType::REVOLUTE);
        break;
      default:
        ASSERT_NE(j, nullptr) << name;
        EXPECT_EQ(j->Type(), sdf::JointType::FIXED);
    }
  }
  EXPECT_EQ(static_cast<int>(sm.LinkCount()), objects + 1);  // and the floor

  const auto dot = testing::RunCommand({"/usr/bin/dot", "-Tsvg", "-o", (dir_ / "m.svg").string(),
                                        Write("m.dot", model::ModelToDot(m))},
                                       30);
  EXPECT_EQ(dot.exit_code, 0) << dot.err;
  EXPECT_GT(fs::file_size(dir_ / "m.svg"), 500u);
}

INSTANTIATE_TEST_SUITE_P(ReferenceScenes, ExportTest,
                         ::testing::Values("desk", "rail-block", "cup-and-saucer", "tray-block",
                                           "glued-blocks"),
                         [](const auto& p) {
                           std::string n = p.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

}  // namespace
}  // namespace hv
