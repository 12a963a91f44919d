#include "devices/scene/scene_json.h"

#include <cmath>
#include <filesystem>

#include <unistd.h>

#include <gtest/gtest.h>

#include "solver/core/format_error.h"
#include "tests/support/random_scene.h"

namespace hv::scene {

// Readable failures: gtest prints a scene as its JSON.
void PrintTo(const Scene& s, std::ostream* os) { *os << SceneToJsonText(s); }

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> SharedScenes() {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(HV_SHARED_DIR) / "scenes";
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".json") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseScene(text, "scene.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kMinimal = R"({
  "format": "hv-scene/1", "name": "minimal",
  "floor": {"size": [0.6, 0.6], "friction": 0.5},
  "objects": [{"id": "block", "shape": {"type": "box", "size": [0.1, 0.05, 0.04]},
               "on": "floor", "pose": {"x": 0.0, "y": 0.0}, "mass": 0.2}]
})";

TEST(SceneJsonTest, EveryReferenceSceneLoadsAndRoundTrips) {
  const auto files = SharedScenes();
  if (files.empty()) GTEST_SKIP() << "no ../shared/scenes beside the checkout";
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    std::vector<std::string> warnings;
    const Scene s = LoadSceneFile(f.string(), &warnings);
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    const Scene back = ParseScene(SceneToJsonText(s), "round-trip");
    EXPECT_EQ(back, s);
    // Writing is deterministic: a second round gives the same text.
    EXPECT_EQ(SceneToJsonText(back), SceneToJsonText(s));
  }
}

TEST(SceneJsonTest, DefaultsFillWhatTheFileLeavesOut) {
  const Scene s = ParseScene(kMinimal, "scene.json");
  ASSERT_EQ(s.objects.size(), 1u);
  const SceneObject& o = s.objects[0];
  EXPECT_EQ(o.pose.yaw, 0.0);
  EXPECT_EQ(o.constraint.type, ConstraintType::kFree);
  EXPECT_TRUE(o.markers.automatic);
  EXPECT_FALSE(o.friction.has_value());
  EXPECT_EQ(s.FrictionOf(0), 0.5);  // the floor's
  EXPECT_EQ(s.devices, DeviceSettings{});
  EXPECT_EQ(s.devices.range_sensor.width, 512);
  EXPECT_EQ(s.devices.range_sensor.height, 242);
  EXPECT_EQ(s.devices.manipulator.max_force_n, 19.6);
  EXPECT_FALSE(s.seed.has_value());
  EXPECT_EQ(s.Seed(), 0);
}

TEST(SceneJsonTest, RailDirectionIsNormalisedOnLoad) {
  std::string text = kMinimal;
  text.replace(text.find("\"mass\": 0.2"), 11,
               R"("mass": 0.2, "constraint": {"type": "rail", "direction": [3.0, 4.0]})");
  const Scene s = ParseScene(text, "scene.json");
  EXPECT_NEAR(s.objects[0].constraint.rail_direction.x(), 0.6, 1e-15);
  EXPECT_NEAR(s.objects[0].constraint.rail_direction.y(), 0.8, 1e-15);
}

TEST(SceneJsonTest, UnknownFieldsAreWarningsNotErrors) {
  std::string text = kMinimal;
  text.replace(text.find("\"mass\""), 6, R"("colour": "red", "mass")");
  std::vector<std::string> warnings;
  ParseScene(text, "scene.json", &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "scene.json: /objects/0/colour: unknown field, ignored");
}

TEST(SceneJsonTest, HeightsFollowTheSupportChain) {
  const Scene s = ParseScene(R"({
    "format": "hv-scene/1", "name": "stack", "floor": {"size": [0.6, 0.6], "friction": 0.5},
    "objects": [
      {"id": "top", "shape": {"type": "cylinder", "radius": 0.02, "height": 0.03}, "on": "mid",
       "pose": {"x": 0.0, "y": 0.0}, "mass": 0.1},
      {"id": "mid", "shape": {"type": "box", "size": [0.1, 0.1, 0.02]}, "on": "base",
       "pose": {"x": 0.0, "y": 0.0}, "mass": 0.1},
      {"id": "base", "shape": {"type": "box", "size": [0.2, 0.2, 0.04]}, "on": "floor",
       "pose": {"x": 0.0, "y": 0.0}, "mass": 0.1}]})",
                             "scene.json");
  EXPECT_DOUBLE_EQ(s.BaseHeight(0), 0.06);
  EXPECT_DOUBLE_EQ(s.TopHeight(0), 0.09);
  EXPECT_DOUBLE_EQ(s.BaseHeight(2), 0.0);
}

TEST(SceneJsonTest, ObjectsAtDifferentHeightsMayShareAFootprint) {
  // A block on the floor under a shelf would overlap; beside the stack's
  // height range it does not.
  const Scene s = ParseScene(R"({
    "format": "hv-scene/1", "name": "levels", "floor": {"size": [0.6, 0.6], "friction": 0.5},
    "objects": [
      {"id": "base", "shape": {"type": "box", "size": [0.2, 0.2, 0.04]}, "on": "floor",
       "pose": {"x": 0.0, "y": 0.0}, "mass": 1.0},
      {"id": "cup", "shape": {"type": "cylinder", "radius": 0.03, "height": 0.05}, "on": "base",
       "pose": {"x": 0.05, "y": 0.0}, "mass": 0.1}]})",
                             "scene.json");
  EXPECT_EQ(s.objects.size(), 2u);
}

TEST(SceneJsonTest, DefaultSceneIsValidAndRoundTrips) {
  const Scene s = DefaultScene();
  EXPECT_NO_THROW(ValidateScene(s, "default"));
  EXPECT_EQ(ParseScene(SceneToJsonText(s), "default"), s);
}

TEST(SceneJsonTest, RandomScenesAreValidAndRoundTrip) {
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE(seed);
    const Scene s = hv::testing::RandomScene(seed);
    ASSERT_NO_THROW(ValidateScene(s, "random")) << SceneToJsonText(s);
    EXPECT_EQ(ParseScene(SceneToJsonText(s), "random"), s);
  }
}

TEST(SceneJsonTest, RandomGeneratorIsDeterministic) {
  EXPECT_EQ(hv::testing::RandomScene(42), hv::testing::RandomScene(42));
  EXPECT_NE(hv::testing::RandomScene(42), hv::testing::RandomScene(43));
}

TEST(SceneJsonTest, ScenesBuiltInCodeAreValidatedToo) {
  Scene s = DefaultScene();
  s.objects[2].pose.x = std::nan("");
  EXPECT_THROW(ValidateScene(s, "code"), FormatError);
  s = DefaultScene();
  s.objects[1].on = "nothing";
  try {
    ValidateScene(s, "code");
    FAIL() << "expected a FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.json_path(), "/objects/1/on");
    EXPECT_EQ(e.rule(), "\"nothing\" names no object");
  }
}

TEST(SceneJsonTest, WriteFileThenLoadGivesTheSameScene) {
  const Scene s = hv::testing::RandomScene(7);
  const fs::path path =
      fs::temp_directory_path() / ("hv_scene_test_" + std::to_string(::getpid()) + ".json");
  WriteSceneFile(s, path.string());
  EXPECT_EQ(LoadSceneFile(path.string()), s);
  fs::remove(path);
}

TEST(SceneJsonTest, OneMessageNamesFilePathAndRule) {
  std::string text = kMinimal;
  text.replace(text.find("\"on\": \"floor\""), 13, "\"on\": \"shelf\"");
  EXPECT_EQ(ErrorOf(text), "scene.json: /objects/0/on: \"shelf\" names no object");
}

}  // namespace
}  // namespace hv::scene
