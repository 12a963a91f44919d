// hveval: accuracy of the pipeline against the scenes' truth, printed.
//   hveval scan [--random N] [--first-seed S] [--noise K]
//   hveval explore [--random N] [--first-seed S] [--noise K] [--estimator ours|paper|both]
//                  [--only NAME] [--verbose 1]
//                  [--fault slipping-finger|occluded-marks]
//   hveval random-scene SEED    prints the generated scene (hv-scene/1)
// Scores every reference scene and N seeded random scenes, seeds S (1 unless
// told) to S+N-1 (stacks, neighbours, cylinders and boxes, all yaws). K
// multiplies the sensor and camera noise of every scene.
//   scan: objects, parents, adjacency, free arcs, centroid error, voxel IoU.
//   explore: every true object's support arc (parent, class, rail direction
//   within 1 degree, axis centre within 2 mm), per class, pushes per object,
//   and arcs classed wrong with confidence >= 0.9; "ours" (Ceres + BIC) and
//   "paper" (formula (1) + 5 mm) side by side.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "server/jobs/explore_job.h"
#include "server/jobs/scan_job.h"
#include "tests/support/explore_eval.h"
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
  // Parts split along a step the top view saw (decompose/top_steps.h).
  std::string steps;
  for (const auto& st : out.value->top_steps) {
    char buf[48];
    std::snprintf(buf, sizeof buf, " step=%.1fmm", 1e3 * (st.high_m - st.low_m));
    steps += buf;
  }
  std::printf("%s%s%s\n", score.Line(s.name).c_str(), steps.c_str(),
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

constexpr double kRailTolRad = M_PI / 180;
constexpr double kAxisTolM = 0.002;
const char* kClasses[] = {"unknown", "free", "bounded", "rail", "axis", "fixed"};

struct ExploreTally {
  int scenes = 0, failed = 0, scenes_all_right = 0, arcs = 0, right = 0, pushes = 0,
      confident_wrong = 0, unknown = 0, failed_pushes = 0, extra_nodes = 0, looks_under = 0,
      layers_found = 0;
  double look_under_s = 0;
  int scan_right_scenes = 0, scan_right_arcs = 0, scan_right_arcs_right = 0;
  int class_total[6] = {}, class_right[6] = {}, class_pushes[6] = {};
  double rail_err_sum = 0, rail_err_max = 0, axis_err_sum = 0, axis_err_max = 0;
  int rail_n = 0, axis_n = 0;
  std::vector<double> friction_ratio;
};

bool g_verbose = false;
std::string g_only;
std::string g_fault;  // a device fault set on every scene (explore)

void RunExplore(hv::scene::Scene s, double noise, hv::jobs::Estimator est, ExploreTally* t) {
  if (!g_only.empty() && s.name != g_only) return;
  s.devices.range_sensor.noise_m *= noise;
  s.devices.camera.noise_dn *= noise;
  if (g_fault == "slipping-finger") s.devices.faults.slipping_finger = true;
  if (g_fault == "occluded-marks") s.devices.faults.occluded_marks = 0.5;
  hv::devices::EmulatedRig rig(s);
  hv::jobs::ExploreJobOptions o;
  o.estimator = est;
  const auto out =
      hv::jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name, o);
  ++t->scenes;
  if (!out.ok()) {
    ++t->failed;
    t->arcs += static_cast<int>(s.objects.size());
    std::printf("%-24s FAILED: %s\n", s.name.c_str(), out.error.c_str());
    return;
  }
  if (g_verbose) {
    for (const auto& p : out.value->pushes) {
      std::vector<double> fs;
      for (const auto& sm : p.record.path)
        if (sm.force_n > 0) fs.push_back(sm.force_n);
      std::sort(fs.begin(), fs.end());
      const double med = fs.empty() ? 0.0 : fs[fs.size() / 2];
      std::printf(
          "    push %s from (%.3f, %.3f, %.3f) along (%.2f, %.2f) arm %.1f mm blocked=%d "
          "travel %.1f mm peak %.2f N median %.2f N: %s\n",
          p.object.c_str(), p.plan.start.x(), p.plan.start.y(), p.plan.start.z(),
          p.plan.direction.x(), p.plan.direction.y(), 1e3 * p.plan.moment_arm_m, p.record.blocked,
          1e3 * p.record.travel_after_contact_m, p.record.peak_force_n, med, p.outcome.c_str());
    }
    const auto truth = rig.TruthForEvaluation();
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      const auto& so = truth.solids[i];
      std::printf("    truth %s on %s %s at (%.3f, %.3f, top %.3f)\n", s.objects[i].id.c_str(),
                  s.objects[i].on.c_str(), kClasses[static_cast<int>(s.objects[i].constraint.type)],
                  so.world_T_body.translation().x(), so.world_T_body.translation().y(),
                  s.TopHeight(i));
    }
    for (const auto& n : out.value->model.nodes) {
      if (n.kind != hv::model::NodeKind::kObject) continue;
      const auto* a = out.value->model.SupportOf(n.id);
      std::printf("    node %s on %s %s at (%.3f, %.3f, top %.3f) marks %zu%s\n", n.id.c_str(),
                  a->parent.c_str(), kClasses[static_cast<int>(a->constraint.type)], n.centroid.x(),
                  n.centroid.y(), n.top_height, n.markers.size(),
                  a->constraint.reason ? (" - " + *a->constraint.reason).c_str() : "");
    }
  }
  const auto sc = hv::testing::ScoreExplore(s, rig.TruthForEvaluation(), out.value->model,
                                            static_cast<int>(out.value->pushes.size()));
  const int right = sc.Right(kRailTolRad, kAxisTolM);
  if (g_verbose)
    for (const auto& a : sc.arcs)
      std::printf("    arc %s %s -> %s %s (%.2f)%s\n", a.truth_id.c_str(),
                  kClasses[static_cast<int>(a.truth)],
                  a.node_id.empty() ? "unmatched" : a.node_id.c_str(),
                  kClasses[static_cast<int>(a.found)], a.confidence,
                  a.Right(kRailTolRad, kAxisTolM) ? "" : "  WRONG");
  // Was the scan already right (objects, up to merged touching neighbours,
  // and parents)? Pushing cannot mend a wrong decomposition.
  const auto scan_score = hv::testing::ScoreScan(s, hv::world::SnapshotAtRest(s), out.value->scan);
  const bool scan_ok = scan_score.matched == scan_score.expected_objects &&
                       scan_score.parents_right == scan_score.matched &&
                       scan_score.found_objects == scan_score.expected_objects;
  if (scan_ok) {
    ++t->scan_right_scenes;
    t->scan_right_arcs += static_cast<int>(sc.arcs.size());
    t->scan_right_arcs_right += right;
  }
  t->arcs += static_cast<int>(sc.arcs.size());
  t->right += right;
  t->pushes += sc.pushes;
  t->failed_pushes += out.value->failed_pushes;
  t->looks_under += out.value->looks_under;
  t->layers_found += out.value->layers_found;
  t->look_under_s += out.value->timings.look_under_s;
  t->confident_wrong += sc.ConfidentlyWrong();
  t->extra_nodes += sc.extra_nodes;
  t->scenes_all_right += right == static_cast<int>(sc.arcs.size());
  std::string wrong;
  for (const auto& a : sc.arcs) {
    const int c = static_cast<int>(a.truth);
    ++t->class_total[c];
    t->class_right[c] += a.Right(kRailTolRad, kAxisTolM);
    t->class_pushes[c] += a.pushes;
    t->unknown += a.found == hv::ConstraintType::kUnknown;
    if (a.rail_direction_error_rad) {
      t->rail_err_sum += *a.rail_direction_error_rad;
      t->rail_err_max = std::max(t->rail_err_max, *a.rail_direction_error_rad);
      ++t->rail_n;
    }
    if (a.friction_weight_ratio) t->friction_ratio.push_back(*a.friction_weight_ratio);
    if (a.axis_center_error_m) {
      t->axis_err_sum += *a.axis_center_error_m;
      t->axis_err_max = std::max(t->axis_err_max, *a.axis_center_error_m);
      ++t->axis_n;
    }
    if (!a.Right(kRailTolRad, kAxisTolM)) {
      char buf[200];
      std::snprintf(buf, sizeof buf, " %s:%s->%s%s(%.2f)", a.truth_id.c_str(),
                    kClasses[static_cast<int>(a.truth)], a.node_id.empty() ? "unmatched:" : "",
                    kClasses[static_cast<int>(a.found)], a.confidence);
      wrong += buf;
      if (a.rail_direction_error_rad)
        wrong += " rail_err_deg=" + std::to_string(*a.rail_direction_error_rad * 180 / M_PI);
      if (a.axis_center_error_m)
        wrong += " axis_err_mm=" + std::to_string(*a.axis_center_error_m * 1e3);
      if (!a.parent_right && !a.node_id.empty()) wrong += " parent-wrong";
    }
  }
  std::printf("%-24s arcs_right=%d/%zu nodes=%d pushes=%d sigma_um=%.1f scan=%s%s\n",
              s.name.c_str(), right, sc.arcs.size(), sc.nodes, sc.pushes,
              1e6 * out.value->mark_sigma_m, scan_ok ? "right" : "WRONG",
              wrong.empty() ? "" : ("  <-" + wrong).c_str());
}

void ExploreSummary(const std::string& name, const ExploreTally& t) {
  const char* n = name.c_str();
  std::printf("%s_scenes=%d\n%s_failed=%d\n%s_scenes_all_right=%d\n", n, t.scenes, n, t.failed, n,
              t.scenes_all_right);
  std::printf("%s_arcs_right=%d/%d\n%s_arcs_right_pct=%.1f\n", n, t.right, t.arcs, n,
              t.arcs ? 100.0 * t.right / t.arcs : 0.0);
  for (int c = 1; c < 6; ++c)
    if (t.class_total[c])
      std::printf("%s_%s_right=%d/%d\n", n, kClasses[c], t.class_right[c], t.class_total[c]);
  std::printf("%s_unknown_arcs=%d\n%s_confidently_wrong=%d\n", n, t.unknown, n, t.confident_wrong);
  std::printf("%s_extra_nodes=%d\n", n, t.extra_nodes);
  std::printf(
      "%s_scan_right_scenes=%d\n%s_scan_right_arcs_right=%d/"
      "%d\n%s_scan_right_arcs_right_pct=%.1f\n",
      n, t.scan_right_scenes, n, t.scan_right_arcs_right, t.scan_right_arcs, n,
      t.scan_right_arcs ? 100.0 * t.scan_right_arcs_right / t.scan_right_arcs : 0.0);
  std::printf("%s_pushes_per_object=%.2f\n", n, t.arcs ? double(t.pushes) / t.arcs : 0.0);
  // By the true class: where the pushes go (pushes on a node that matched no
  // true object count in the total only).
  for (int c = 1; c < 6; ++c)
    if (t.class_total[c])
      std::printf("%s_%s_pushes_per_object=%.2f\n", n, kClasses[c],
                  double(t.class_pushes[c]) / t.class_total[c]);
  // Not in pushes_per_object: attempts the manipulator could not make.
  std::printf("%s_failed_pushes=%d\n", n, t.failed_pushes);
  std::printf("%s_looks_under=%d\n", n, t.looks_under);
  std::printf("%s_layers_found=%d\n", n, t.layers_found);
  std::printf("%s_look_under_s_per_look=%.3f\n", n,
              t.looks_under > 0 ? t.look_under_s / t.looks_under : 0.0);
  if (t.rail_n)
    std::printf("%s_rail_direction_error_deg_mean=%.3f\n%s_rail_direction_error_deg_max=%.3f\n", n,
                t.rail_err_sum / t.rail_n * 180 / M_PI, n, t.rail_err_max * 180 / M_PI);
  if (!t.friction_ratio.empty()) {
    std::vector<double> r = t.friction_ratio;
    std::sort(r.begin(), r.end());
    std::printf(
        "%s_friction_weight_over_truth_median=%.2f\n%s_friction_weight_over_truth_p10=%.2f\n"
        "%s_friction_weight_over_truth_p90=%.2f\n",
        n, r[r.size() / 2], n, r[r.size() / 10], n, r[(9 * r.size()) / 10]);
  }
  if (t.axis_n)
    std::printf("%s_axis_center_error_mm_mean=%.2f\n%s_axis_center_error_mm_max=%.2f\n", n,
                1e3 * t.axis_err_sum / t.axis_n, n, 1e3 * t.axis_err_max);
}

}  // namespace

int Explore(int first_seed, int random, double noise, const std::string& estimators) {
  std::vector<std::pair<std::string, hv::jobs::Estimator>> runs;
  if (estimators != "paper") runs.emplace_back("ours", hv::jobs::Estimator::kModelSelection);
  if (estimators != "ours") runs.emplace_back("paper", hv::jobs::Estimator::kPaper);
  std::vector<hv::scene::Scene> reference;
  const std::filesystem::path dir = std::filesystem::path(HV_SHARED_DIR) / "scenes";
  if (std::filesystem::exists(dir)) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) reference.push_back(hv::scene::LoadSceneFile(f.string()));
  }
  std::printf(
      "# explore: noise x%.1f%s%s; right = parent and class right, rail within 1 deg, axis "
      "centre within 2 mm\n",
      noise, g_fault.empty() ? "" : ", fault ", g_fault.c_str());
  for (const auto& [name, est] : runs) {
    ExploreTally ref, gen;
    std::printf("# estimator %s\n", name.c_str());
    for (const auto& s : reference) RunExplore(s, noise, est, &ref);
    for (int seed = first_seed; seed < first_seed + random; ++seed)
      RunExplore(hv::testing::RandomScene(seed), noise, est, &gen);
    ExploreSummary(name + "_reference", ref);
    ExploreSummary(name + "_random", gen);
  }
  return 0;
}

// A whole number >= `least`, all of it (atoi would take "12x" and "x" as 12 and 0).
static bool WholeNumber(const char* text, long least, long* v) {
  char* end = nullptr;
  *v = std::strtol(text, &end, 10);
  return end != text && *end == '\0' && *v >= least && *v < (1L << 30);
}

int main(int argc, char** argv) {
  const std::string mode = argc >= 2 ? argv[1] : "";
  if (mode == "random-scene" && argc == 3) {  // the generated scene, to run it elsewhere
    long seed = 0;
    if (!WholeNumber(argv[2], 1, &seed)) {
      std::fprintf(stderr, "hveval: random-scene \"%s\": the seed must be a whole number >= 1\n",
                   argv[2]);
      return 2;
    }
    std::printf(
        "%s", hv::scene::SceneToJsonText(hv::testing::RandomScene(static_cast<int>(seed))).c_str());
    return 0;
  }
  const char* usage =
      "usage: hveval scan [--random N] [--first-seed S] [--noise K]\n"
      "       hveval explore [--random N] [--first-seed S] [--noise K]\n"
      "                      [--estimator ours|paper|both] [--only NAME] [--verbose 1]\n"
      "                      [--fault slipping-finger|occluded-marks]\n"
      "       hveval random-scene SEED\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {  // before anything runs: the evaluation takes minutes
      std::printf("%s", usage);
      return 0;
    }
  }
  if (mode != "scan" && mode != "explore") {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  int random = 50;
  int first_seed = 1;
  double noise = 1.0;
  std::string estimator = "both";
  for (int i = 2; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "hveval: %s needs a value\n%s", flag.c_str(), usage);
      return 2;
    }
    if (flag == "--random") {
      long v = 0;
      if (!WholeNumber(argv[i + 1], 0, &v)) {
        std::fprintf(stderr, "hveval: --random \"%s\": must be a whole number >= 0\n", argv[i + 1]);
        return 2;
      }
      random = static_cast<int>(v);
    } else if (flag == "--first-seed") {
      long v = 0;
      if (!WholeNumber(argv[i + 1], 1, &v)) {
        std::fprintf(stderr, "hveval: --first-seed \"%s\": must be a whole number >= 1\n",
                     argv[i + 1]);
        return 2;
      }
      first_seed = static_cast<int>(v);
    } else if (flag == "--noise") {
      char* end = nullptr;
      noise = std::strtod(argv[i + 1], &end);
      if (end == argv[i + 1] || *end != '\0' || !std::isfinite(noise) || !(noise > 0)) {
        std::fprintf(stderr, "hveval: --noise \"%s\": must be a number > 0\n", argv[i + 1]);
        return 2;
      }
    } else if (flag == "--only") {
      g_only = argv[i + 1];
    } else if (flag == "--fault" && mode == "explore") {
      g_fault = argv[i + 1];
      if (g_fault != "slipping-finger" && g_fault != "occluded-marks") {
        std::fprintf(stderr, "hveval: --fault \"%s\": must be slipping-finger or occluded-marks\n",
                     g_fault.c_str());
        return 2;
      }
    } else if (flag == "--verbose") {
      g_verbose = std::string(argv[i + 1]) != "0";
    } else if (flag == "--estimator" && mode == "explore") {
      estimator = argv[i + 1];
      if (estimator != "ours" && estimator != "paper" && estimator != "both") {
        std::fprintf(stderr, "hveval: --estimator must be ours, paper or both\n");
        return 2;
      }
    } else {
      std::fprintf(stderr, "hveval: unknown flag %s\n%s", flag.c_str(), usage);
      return 2;
    }
  }
  if (mode == "explore") return Explore(first_seed, random, noise, estimator);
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
  for (int seed = first_seed; seed < first_seed + random; ++seed)
    Run(hv::testing::RandomScene(seed), noise, &generated);
  Summary("reference", reference);
  Summary("random", generated);
  return 0;
}
