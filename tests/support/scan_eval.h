#pragma once
// Scoring a scan against the scene's truth (evaluation only).
//
// The volume cannot separate objects of the same height that stand on the
// same carrier and touch (the paper's 6.1 case, told apart by pushing), so
// the expected objects are the true ones with such groups merged; the
// score says how many merges that took.

#include <string>
#include <vector>

#include "devices/scene/scene.h"
#include "devices/world/solids.h"
#include "solver/scan/initial_model.h"

namespace hv::testing {

struct ScanScore {
  int expected_objects = 0;
  int found_objects = 0;
  int merged_groups = 0;         ///< same-height touching neighbours seen as one
  int matched = 0;               ///< expected objects matched to a found one
  int parents_right = 0;         ///< matched objects whose support parent is right
  bool adjacency_right = false;  ///< found adjacency pairs == expected (among matched)
  bool free_arcs_right = false;
  double max_centroid_error_m = 0.0;
  double mean_centroid_error_m = 0.0;
  double iou = 0.0;

  bool AllRight(double centroid_tol_m, double min_iou) const;
  std::string Line(const std::string& name) const;
};

ScanScore ScoreScan(const scene::Scene& scene, const world::Snapshot& truth,
                    const scan::ScanOutput& scan);

}  // namespace hv::testing
