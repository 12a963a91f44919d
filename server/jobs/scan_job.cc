#include "server/jobs/scan_job.h"

#include <cmath>

#include "solver/observe/range_fusion.h"

namespace hv::jobs {
namespace {

// One view, captured again while the sensor drops many returns at random
// (the pose does not change, so the captures fuse pixel by pixel), until
// under 1% would stay missing or `max_captures` are taken.
devices::DeviceResult<RangeImage> CaptureView(devices::RangeSensor& sensor,
                                              const Eigen::Isometry3d& pose, int max_captures,
                                              int* captures) {
  auto first = sensor.Capture(pose);
  *captures = 1;
  if (!first.ok()) return first;
  const double p = observe::EstimateDropout(*first.value);
  for (double missing = p; missing > 0.01 && *captures < max_captures; missing *= p) {
    auto again = sensor.Capture(pose);
    if (!again.ok()) break;  // what the first capture saw still stands
    observe::FillMissingReturns(&*first.value, *again.value);
    ++*captures;
  }
  return first;
}

}  // namespace

Result<scan::ScanOutput> RunScan(Devices d, const std::string& scene_name, const ScanJobOptions& o,
                                 const Progress& progress) {
  using R = Result<scan::ScanOutput>;
  auto report = [&](double f, const std::string& stage) {
    if (progress) progress(f, stage);
  };
  // Bad options are refused before any device moves.
  if (std::string why; !o.scan.IsValid(&why)) return R::Fail("scan: options: " + why);
  if (!(o.top_view_height_m > 0)) return R::Fail("scan: options: top_view_height_m must be > 0");
  if (o.max_captures_per_view < 1)
    return R::Fail("scan: options: max_captures_per_view must be >= 1");
  scan::ScanObservations obs;
  const Eigen::Isometry3d top = LookAt({0, 0, o.top_view_height_m}, {0, 0, 0});
  report(0.0, "moving the range sensor to the top view");
  if (auto moved = d.manipulator.MoveSensorTo(top); !moved.ok())
    return R::Fail("scan: " + moved.error);
  int captures = 1;
  auto top_image = CaptureView(d.range_sensor, top, o.max_captures_per_view, &captures);
  if (!top_image.ok()) return R::Fail("scan: top view: " + top_image.error);
  obs.views.push_back(std::move(*top_image.value));
  const auto count = [](int n) {
    return n > 1 ? " (" + std::to_string(n) + " captures fused: many returns dropped)" : "";
  };
  report(0.15,
         std::string("top view captured") + count(captures) + "; planning the side viewpoints");
  auto plan = observe::PlanViewpoints(obs.views[0]);
  if (!plan.ok()) return R::Fail("scan: " + plan.error);
  for (std::size_t i = 0; i < plan.value->sides.size(); ++i) {
    const auto& pose = plan.value->sides[i];
    const std::string name = observe::ViewpointPlan::kNames[i];
    if (plan.value->brought_in_m[i] > 0)
      report(0.15 + 0.12 * i,
             name + " view brought " +
                 std::to_string(static_cast<int>(1e3 * plan.value->brought_in_m[i])) +
                 " mm nearer to stay within the arm's reach");
    if (auto moved = d.manipulator.MoveSensorTo(pose); !moved.ok())
      return R::Fail("scan: " + name + " view: " + moved.error);
    auto img = CaptureView(d.range_sensor, pose, o.max_captures_per_view, &captures);
    if (!img.ok()) return R::Fail("scan: " + name + " view: " + img.error);
    obs.views.push_back(std::move(*img.value));
    report(0.15 + 0.12 * (i + 1), name + " view captured" + count(captures));
  }
  auto frame = d.camera.Capture();
  if (!frame.ok()) return R::Fail("scan: camera: " + frame.error);
  obs.top_frame = std::move(*frame.value);
  report(0.7, "carving the volume and decomposing it into objects");
  auto out = scan::ComputeScan(obs, scene_name, o.scan);
  if (!out.ok()) return out;
  std::string done = "scan done: " + std::to_string(out.value->parts.parts.size()) + " objects";
  if (const auto n = out.value->top_steps.size())
    done += " (" + std::to_string(n) + (n == 1 ? " part" : " parts") +
            " split along a step the top view saw in it)";
  report(1.0, done);
  return out;
}

}  // namespace hv::jobs
