#include "server/jobs/scan_job.h"

namespace hv::jobs {

Result<scan::ScanOutput> RunScan(Devices d, const std::string& scene_name, const ScanJobOptions& o,
                                 const Progress& progress) {
  using R = Result<scan::ScanOutput>;
  auto report = [&](double f, const std::string& stage) {
    if (progress) progress(f, stage);
  };
  scan::ScanObservations obs;
  const Eigen::Isometry3d top = LookAt({0, 0, o.top_view_height_m}, {0, 0, 0});
  report(0.0, "moving the range sensor to the top view");
  if (auto moved = d.manipulator.MoveSensorTo(top); !moved.ok())
    return R::Fail("scan: " + moved.error);
  auto top_image = d.range_sensor.Capture(top);
  if (!top_image.ok()) return R::Fail("scan: top view: " + top_image.error);
  obs.views.push_back(std::move(*top_image.value));
  report(0.15, "top view captured; planning the side viewpoints");
  auto plan = observe::PlanViewpoints(obs.views[0]);
  if (!plan.ok()) return R::Fail("scan: " + plan.error);
  for (std::size_t i = 0; i < plan.value->sides.size(); ++i) {
    const auto& pose = plan.value->sides[i];
    const std::string name = observe::ViewpointPlan::kNames[i];
    if (auto moved = d.manipulator.MoveSensorTo(pose); !moved.ok())
      return R::Fail("scan: " + name + " view: " + moved.error);
    auto img = d.range_sensor.Capture(pose);
    if (!img.ok()) return R::Fail("scan: " + name + " view: " + img.error);
    obs.views.push_back(std::move(*img.value));
    report(0.15 + 0.12 * (i + 1), name + " view captured");
  }
  auto frame = d.camera.Capture();
  if (!frame.ok()) return R::Fail("scan: camera: " + frame.error);
  obs.top_frame = std::move(*frame.value);
  report(0.7, "carving the volume and decomposing it into objects");
  auto out = scan::ComputeScan(obs, scene_name, o.scan);
  if (!out.ok()) return out;
  report(1.0, "scan done: " + std::to_string(out.value->parts.parts.size()) + " objects");
  return out;
}

}  // namespace hv::jobs
