// hvbench: the project's benchmarks. Each prints name=value lines (units in
// the name) and ends with its headline figure.
//   hvbench capture [--quick]   one 512 x 242 range image of desk.json (goal < 5 ms), and a camera
//   frame hvbench push [--quick]      push simulation speed against real time (goal >= 20)
// Later stages add carve, explore, rpc, fanout and sim.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "devices/camera/camera.h"
#include "devices/physics/tabletop_physics.h"
#include "devices/range_sensor/range_sensor.h"
#include "devices/scene/scene_json.h"

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * (v.size() - 1))];
}

hv::scene::Scene Desk() {
  return hv::scene::LoadSceneFile(std::string(HV_SHARED_DIR) + "/scenes/desk.json");
}

int Capture(bool quick) {
  const hv::scene::Scene scene = Desk();
  const hv::world::Snapshot world = hv::world::SnapshotAtRest(scene);
  hv::devices::EmulatedRangeSensor sensor([&] { return world; }, scene.devices.range_sensor,
                                          scene.Seed());
  const int n = quick ? 10 : 50;
  std::vector<double> ms;
  for (const char* view : {"top", "front", "rear", "left", "right"}) {
    const auto pose = *hv::devices::StandardViewpoint(view);
    for (int i = 0; i < n; ++i) {
      const auto t0 = Clock::now();
      const auto r = sensor.Capture(pose);
      ms.push_back(1e3 * Seconds(t0, Clock::now()));
      if (!r.ok()) return 1;
    }
  }
  hv::devices::EmulatedCamera camera([&] { return world; }, scene.devices.camera, scene.Seed());
  std::vector<double> cam_ms;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const auto f = camera.Capture();
    cam_ms.push_back(1e3 * Seconds(t0, Clock::now()));
    if (!f.ok()) return 1;
  }
  std::printf("camera_frame_pixels=%d\n", scene.devices.camera.width * scene.devices.camera.height);
  std::printf("camera_frame_ms=%.3f\n", Percentile(cam_ms, 0.5));
  std::printf("capture_pixels=%d\n",
              scene.devices.range_sensor.width * scene.devices.range_sensor.height);
  std::printf("capture_samples=%zu\n", ms.size());
  std::printf("capture_p90_ms=%.3f\n", Percentile(ms, 0.9));
  std::printf("capture_ms=%.3f\n", Percentile(ms, 0.5));
  return 0;
}

int Push(bool quick) {
  const hv::scene::Scene scene = Desk();
  // Pushes a person would make on the desk: the book off-centre, the drawer
  // along and across its rail, a brick into its neighbour, the cup's rim.
  struct Case {
    const char* name;
    Eigen::Vector3d start;
    Eigen::Vector2d dir;
  };
  const std::vector<Case> cases = {
      {"book", {-0.1, -0.01, 0.032}, {1, 0}},         {"drawer_along", {0.05, 0.12, 0.035}, {1, 0}},
      {"drawer_across", {0.15, 0.03, 0.035}, {0, 1}}, {"brick", {-0.3, -0.2, 0.025}, {1, 0}},
      {"cup_rim", {-0.025, -0.02, 0.06}, {0, 1}},
  };
  double simulated = 0, wall = 0, robot = 0;
  const int rounds = quick ? 1 : 3;
  for (int r = 0; r < rounds; ++r) {
    for (const auto& c : cases) {
      hv::physics::TabletopPhysics physics(scene);
      hv::physics::PushCommand cmd;
      cmd.start = c.start;
      cmd.direction = c.dir;
      const auto t0 = Clock::now();
      const auto out = physics.Push(cmd);
      const double w = Seconds(t0, Clock::now());
      if (!out.ok()) {
        std::fprintf(stderr, "push %s failed: %s\n", c.name, out.error.c_str());
        return 1;
      }
      if (r == 0) {
        std::printf(
            "push_%s_wall_ms=%.1f push_%s_simulated_s=%.3f push_%s_peak_force_n=%.2f "
            "push_%s_blocked=%d\n",
            c.name, 1e3 * w, c.name, out.value->simulated_s, c.name, out.value->peak_force_n,
            c.name, out.value->blocked ? 1 : 0);
      }
      simulated += out.value->simulated_s;
      robot += out.value->duration_s;
      wall += w;
    }
  }
  std::printf("push_simulated_s=%.3f\n", simulated);
  std::printf("push_robot_s=%.3f\n", robot);
  std::printf("push_wall_s=%.3f\n", wall);
  std::printf("push_vs_realtime=%.1f\n", simulated / wall);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: hvbench capture|push [--quick]\n");
    return 2;
  }
  const std::string what = argv[1];
  const bool quick = argc > 2 && std::string(argv[2]) == "--quick";
  try {
    if (what == "capture") return Capture(quick);
    if (what == "push") return Push(quick);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hvbench: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "hvbench: unknown benchmark \"%s\" (capture, push)\n", what.c_str());
  return 2;
}
