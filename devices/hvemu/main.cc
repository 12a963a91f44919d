// hvemu: the device emulators on their own (../shared/spec/commands.md).
//   hvemu SCENE capture [--view top|front|rear|left|right] [--out DIR]
//   hvemu SCENE push OBJECT --point X,Y,Z --direction DX,DY [--distance M]
// capture writes the 16-bit range PNG (tenths of a millimetre, 0 = no
// return) and a colour preview, and prints one JSON line with the sensor pose
// and intrinsics. push simulates the finger on the scene's Simbody model and
// prints the true motion of every object, the peak force and whether the
// force limit stopped the finger.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "devices/camera/camera.h"
#include "devices/io/images.h"
#include "devices/physics/tabletop_physics.h"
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
  auto* push = app.add_subcommand("push", "push an object with the emulated finger");
  std::string object;
  std::vector<double> point, direction;
  double distance = -1.0;
  push->add_option("OBJECT", object, "the object pushed")->required();
  push->add_option("--point", point, "finger start X,Y,Z (outside every object)")
      ->required()
      ->delimiter(',')
      ->expected(3);
  push->add_option("--direction", direction, "push direction DX,DY")
      ->required()
      ->delimiter(',')
      ->expected(2);
  std::string frames_dir;
  push->add_option("--frames", frames_dir,
                   "write the camera frames seen during the push (every 0.1 s) into DIR");
  push->add_option("--distance", distance,
                   "finger travel after contact, m (default: the scene's push_distance_m)")
      ->check(CLI::NonNegativeNumber);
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

  if (push->parsed()) {
    if (!scene.IndexOf(object)) {
      std::cerr << "hvemu: push: \"" << object << "\" names no object of " << scene_file << "\n";
      return kExitInvalid;
    }
    for (double v : point) {
      if (!std::isfinite(v)) {
        std::cerr << "hvemu: push: --point must be three finite numbers\n";
        return kExitInvalid;
      }
    }
    if (!std::isfinite(direction[0]) || !std::isfinite(direction[1]) ||
        std::hypot(direction[0], direction[1]) < 1e-9) {
      std::cerr << "hvemu: push: --direction must be two finite numbers, not both zero\n";
      return kExitInvalid;
    }
    hv::physics::TabletopPhysics physics(scene);
    hv::physics::PushCommand cmd;
    cmd.start = {point[0], point[1], point[2]};
    cmd.direction = {direction[0], direction[1]};
    cmd.travel_after_contact_m =
        distance >= 0 ? distance : scene.devices.manipulator.push_distance_m;
    cmd.speed_m_s = scene.devices.manipulator.push_speed_m_s;
    cmd.max_force_n = scene.devices.manipulator.max_force_n;
    hv::devices::EmulatedCamera camera([&] { return physics.Snapshot(); }, scene.devices.camera,
                                       scene.Seed());
    int frame_index = 0;
    std::string frame_error;
    auto write_frame = [&](double t, const hv::world::Snapshot& w, const Eigen::Vector3d& finger) {
      char name[32];
      std::snprintf(name, sizeof name, "camera-%03d.png", frame_index++);
      try {
        hv::devices::WriteCameraPng(camera.Render(w, finger, t),
                                    (std::filesystem::path(frames_dir) / name).string());
      } catch (const std::exception& e) {
        frame_error = e.what();
      }
    };
    if (!frames_dir.empty()) std::filesystem::create_directories(frames_dir);
    const auto r = frames_dir.empty() ? physics.Push(cmd) : physics.Push(cmd, 0.1, write_frame);
    if (!frame_error.empty()) {
      std::cerr << "hvemu: " << frame_error << "\n";
      return kExitFailed;
    }
    if (!r.ok()) {
      std::cerr << "hvemu: " << r.error << "\n";
      return kExitFailed;
    }
    nlohmann::ordered_json line;
    line["objects"] = nlohmann::ordered_json::array();
    for (const auto& m : r.value->motions)
      line["objects"].push_back({{"id", m.id}, {"theta", m.theta}, {"t", {m.t.x(), m.t.y()}}});
    line["peak_force_n"] = r.value->peak_force_n;
    line["blocked"] = r.value->blocked;
    line["travel_after_contact_m"] = r.value->travel_after_contact_m;
    line["duration_s"] = r.value->duration_s;
    std::cout << line.dump() << "\n";
    return kExitOk;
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
    hv::devices::EmulatedCamera camera([&] { return world; }, scene.devices.camera, scene.Seed());
    const auto frame = camera.Capture();
    if (!frame.ok()) throw std::runtime_error(frame.error);
    const std::string camera_png = (std::filesystem::path(out_dir) / "camera.png").string();
    hv::devices::WriteCameraPng(*frame.value, camera_png);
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
    const auto& ck = frame.value->intrinsics;
    line["camera_frame"] = camera_png;
    line["camera_intrinsics"] = {{"width", ck.width}, {"height", ck.height}, {"fx", ck.fx},
                                 {"fy", ck.fy},       {"cx", ck.cx},         {"cy", ck.cy}};
    line["world_T_camera"] = PoseJson(frame.value->world_T_camera);
    std::cout << line.dump() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "hvemu: " << e.what() << "\n";
    return kExitFailed;
  }
  return kExitOk;
}
