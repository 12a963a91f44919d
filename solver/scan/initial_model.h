#pragma once
// From the scan's observations (five range images, a camera frame from
// above) to the initial relational constraint graph: floor at the root,
// support arcs, adjacency arcs, free arcs from the leaves, node properties,
// free spaces, every constraint unknown, complete = false (paper 4.2, Fig. 6).

#include <string>
#include <vector>

#include "solver/carve/volume.h"
#include "solver/core/result.h"
#include "solver/core/sensor_data.h"
#include "solver/decompose/decompose.h"
#include "solver/decompose/top_steps.h"
#include "solver/model/model.h"
#include "solver/observe/marks.h"
#include "solver/observe/viewpoints.h"

namespace hv::scan {

struct ScanOptions {
  carve::VolumeOptions volume;
  decompose::DecomposeOptions decompose;
  decompose::TopStepOptions top_steps;  ///< flush neighbours told apart by the top view
  observe::MarkOptions marks;
  double mark_on_top_margin_m =
      0.004;  ///< a mark may sit this far outside a top's hull (marks keep 6 mm from a child)
  /// False with the offending option named (prefixed by its group) in `why`.
  bool IsValid(std::string* why) const;
};

struct ScanObservations {
  std::vector<RangeImage> views;  ///< the top view first, then the four sides
  CameraFrame top_frame;          ///< the camera above the table
};

struct ScanOutput {
  model::Model model;
  carve::Volume volume;
  decompose::Decomposition parts;
  std::vector<observe::DetectedMark> marks;   ///< every mark found in the frame
  std::vector<decompose::TopStep> top_steps;  ///< parts split where the top view saw a step
};

/// Fails with a reason (empty view, no objects) rather than returning a model
/// that pretends to know.
Result<ScanOutput> ComputeScan(const ScanObservations& observations, const std::string& scene_name,
                               const ScanOptions& options = {});

}  // namespace hv::scan
