// hvemu: the device emulators on their own (../shared/spec/commands.md).
//   hvemu SCENE capture [--view top|front|rear|left|right] [--out DIR]
// Writes the 16-bit range PNG (tenths of a millimetre, 0 = no return) and a
// colour preview, and prints one JSON line with the sensor pose and
// intrinsics. The camera frame and `push` come with the camera and
// manipulator emulators.

#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "devices/io/range_png.h"
#include "devices/range_sensor/range_sensor.h"
#include "devices/scene/scene_json.h"
#include "solver/core/format_error.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitInvalid = 2;

nlohmann::ordered_json PoseJson(const Eigen::Isometry3d& t) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    rows.push_back({t.linear()(r, 0), t.linear()(r, 1), t.linear()(r, 2)});
  return {{"translation", {t.translation().x(), t.translation().y(), t.translation().z()}},
          {"rotation", rows}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvemu: the Haptic Vision device emulators on their own"};
  std::string scene_file, view = "top", out_dir = ".";
  app.add_option("SCENE", scene_file, "hv-scene/1 file")->required();
  auto* capture = app.add_subcommand("capture", "capture a range image from a viewpoint");
  capture->add_option("--view", view, "viewpoint")
      ->check(CLI::IsMember({"top", "front", "rear", "left", "right"}));
  capture->add_option("--out", out_dir, "output folder");
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitInvalid;
  }

  hv::scene::Scene scene;
  try {
    scene = hv::scene::LoadSceneFile(scene_file);
  } catch (const hv::FormatError& e) {
    std::cerr << e.what() << "\n";
    return kExitInvalid;
  }

  const hv::world::Snapshot world = hv::world::SnapshotAtRest(scene);
  hv::devices::EmulatedRangeSensor sensor([&] { return world; }, scene.devices.range_sensor,
                                          scene.Seed());
  const Eigen::Isometry3d world_T_sensor = *hv::devices::StandardViewpoint(view);
  const auto result = sensor.Capture(world_T_sensor);
  if (!result.ok()) {
    std::cerr << "hvemu: capture failed: " << result.error << "\n";
    return kExitFailed;
  }
  const auto& img = *result.value;
  try {
    std::filesystem::create_directories(out_dir);
    const std::string range =
        (std::filesystem::path(out_dir) / ("range-" + view + ".png")).string();
    const std::string preview =
        (std::filesystem::path(out_dir) / ("range-" + view + "-preview.png")).string();
    hv::devices::WriteRangePng(img, range);
    hv::devices::WriteRangePreview(img, preview);
    const auto& k = img.intrinsics;
    nlohmann::ordered_json line;
    line["view"] = view;
    line["range_image"] = range;
    line["preview"] = preview;
    line["depth_unit_m"] = hv::devices::EmulatedRangeSensor::kDepthQuantumM;
    line["intrinsics"] = {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
                          {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
    line["world_T_sensor"] = PoseJson(img.world_T_sensor);
    line["return_fraction"] = img.ReturnFraction();
    std::cout << line.dump() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "hvemu: " << e.what() << "\n";
    return kExitFailed;
  }
  return kExitOk;
}
