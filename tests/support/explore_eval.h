#pragma once
// Scoring an exploration against the scene's truth (evaluation only): every
// true object matched to a model node by its final centroid, and for each its
// support arc: parent, class, rail direction, axis centre.

#include <string>
#include <vector>

#include "devices/scene/scene.h"
#include "devices/world/solids.h"
#include "solver/model/model.h"

namespace hv::testing {

struct ArcScore {
  std::string truth_id;
  std::string node_id;  ///< empty when no node matched
  ConstraintType truth = ConstraintType::kUnknown;
  ConstraintType found = ConstraintType::kUnknown;
  double confidence = 0.0;
  bool parent_right = false;
  bool type_right = false;
  std::optional<double> rail_direction_error_rad;
  std::optional<double> axis_center_error_m;
  /// free arcs: measured friction x weight over the true mu m g
  std::optional<double> friction_weight_ratio;
  int pushes = 0;
  bool Right(double rail_tol_rad, double axis_tol_m) const;
};

struct ExploreScore {
  std::vector<ArcScore> arcs;  ///< one per true object
  int nodes = 0;               ///< object nodes in the model
  /// Object nodes no true object matched: a split that made two of one
  /// object, or a merge of two whose centroid lies near neither.
  int extra_nodes = 0;
  int pushes = 0;  ///< pushes the exploration made
  bool complete = false;
  int Right(double rail_tol_rad, double axis_tol_m) const;
  /// Wrong class with confidence >= 0.9 (what must never happen).
  int ConfidentlyWrong() const;
};

ExploreScore ScoreExplore(const scene::Scene& scene, const world::Snapshot& truth_now,
                          const model::Model& model, int pushes);

}  // namespace hv::testing
