#pragma once
// The scan job: drive the devices through the paper's observation sequence
// (top view, viewpoint planning, four side views, a camera frame) and compute
// the initial model. The same code serves `hvd --once scan` and the daemon.

#include <functional>
#include <string>

#include "devices/camera/camera.h"
#include "devices/manipulator/manipulator.h"
#include "devices/range_sensor/range_sensor.h"
#include "solver/core/result.h"
#include "solver/scan/initial_model.h"

namespace hv::jobs {

struct Devices {
  devices::RangeSensor& range_sensor;
  devices::Camera& camera;
  devices::Manipulator& manipulator;
};

/// fraction in [0, 1] and what is being done.
using Progress = std::function<void(double fraction, const std::string& stage)>;

struct ScanJobOptions {
  scan::ScanOptions scan;
  double top_view_height_m = 0.8;  ///< V_top = (0, 0, H) above the table centre
  /// A view whose returns drop out at random is captured again and fused, up
  /// to this many captures (observe::EstimateDropout decides).
  int max_captures_per_view = 3;
};

Result<scan::ScanOutput> RunScan(Devices devices, const std::string& scene_name,
                                 const ScanJobOptions& options = {},
                                 const Progress& progress = nullptr);

}  // namespace hv::jobs
