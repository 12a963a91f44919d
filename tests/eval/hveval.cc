// hveval: accuracy of the pipeline against the scenes' truth, printed.
//   hveval scan [--random N] [--noise K]
// Scores every reference scene and N seeded random scenes (stacks,
// neighbours, cylinders and boxes, all yaws): objects, parents, adjacency,
// free arcs, centroid error and voxel IoU. K multiplies the sensor and
// camera noise of every scene.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "server/jobs/scan_job.h"
#include "tests/support/random_scene.h"
#include "tests/support/scan_eval.h"

namespace {

constexpr double kCentroidTolM = 0.002;
constexpr double kMinIoU = 0.9;

struct Tally {
  int scenes = 0, all_right = 0, failed = 0;
  double iou = 0, centroid = 0;
};

void Run(hv::scene::Scene s, double noise, Tally* t) {
  s.devices.range_sensor.noise_m *= noise;
  s.devices.camera.noise_dn *= noise;
  hv::devices::EmulatedRig rig(s);
  const auto out = hv::jobs::RunScan({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name);
  ++t->scenes;
  if (!out.ok()) {
    ++t->failed;
    std::printf("%-24s FAILED: %s\n", s.name.c_str(), out.error.c_str());
    return;
  }
  const auto score = hv::testing::ScoreScan(s, rig.TruthForEvaluation(), *out.value);
  t->all_right += score.AllRight(kCentroidTolM, kMinIoU);
  t->iou += score.iou;
  t->centroid += score.mean_centroid_error_m;
  std::printf("%s%s\n", score.Line(s.name).c_str(),
              score.AllRight(kCentroidTolM, kMinIoU) ? "" : "  <-");
}

void Summary(const char* name, const Tally& t) {
  const int ok = t.scenes - t.failed;
  std::printf(
      "%s_scenes=%d\n%s_all_right=%d\n%s_failed=%d\n%s_mean_iou=%.3f\n%s_mean_centroid_error_mm=%."
      "2f\n",
      name, t.scenes, name, t.all_right, name, t.failed, name, ok ? t.iou / ok : 0.0, name,
      ok ? 1e3 * t.centroid / ok : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "scan") {
    std::fprintf(stderr, "usage: hveval scan [--random N] [--noise K]\n");
    return 2;
  }
  int random = 50;
  double noise = 1.0;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--random") {
      random = std::atoi(argv[i + 1]);
    } else if (flag == "--noise") {
      noise = std::atof(argv[i + 1]);
    } else {
      std::fprintf(stderr, "hveval: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  std::printf(
      "# all right = every object found, every parent, adjacency and free arc right, centroids "
      "within "
      "%.0f mm, IoU >= %.2f; noise x%.1f\n",
      1e3 * kCentroidTolM, kMinIoU, noise);
  Tally reference, generated;
  const std::filesystem::path dir = std::filesystem::path(HV_SHARED_DIR) / "scenes";
  if (std::filesystem::exists(dir)) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) Run(hv::scene::LoadSceneFile(f.string()), noise, &reference);
  }
  for (int seed = 1; seed <= random; ++seed) Run(hv::testing::RandomScene(seed), noise, &generated);
  Summary("reference", reference);
  Summary("random", generated);
  return 0;
}
