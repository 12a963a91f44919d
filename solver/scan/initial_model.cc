#include "solver/scan/initial_model.h"

#include <algorithm>

#include "solver/core/format_error.h"
#include "solver/model/model_json.h"

namespace hv::scan {
namespace {

std::string ObjectId(std::size_t i) { return "o" + std::to_string(i + 1); }

// The distance from p to a convex polygon, 0 inside.
double DistanceOutside(const Polygon2& poly, const Eigen::Vector2d& p) {
  if (poly.size() < 3) return INFINITY;
  if (PolygonContains(poly, p)) return 0.0;
  return decompose::ConvexDistance(poly, Polygon2{p});
}

}  // namespace

Result<ScanOutput> ComputeScan(const ScanObservations& obs, const std::string& scene_name,
                               const ScanOptions& o) {
  using R = Result<ScanOutput>;
  if (obs.views.empty()) return R::Fail("scan: no range image");
  std::vector<const RangeImage*> views;
  for (const auto& v : obs.views) views.push_back(&v);
  auto vol = carve::CarveVolume(views, o.volume);
  if (!vol.ok()) return R::Fail("scan: " + vol.error);
  auto parts = decompose::Decompose(*vol.value, o.volume.workspace_m, o.decompose);
  if (!parts.ok()) return R::Fail("scan: " + parts.error);

  ScanOutput out;
  const auto& P = parts.value->parts;
  // Marks: each goes to the highest top whose outline holds it at that height.
  double mean_top = 0;
  for (const auto& p : P) mean_top += p.top_height;
  mean_top /= P.size();
  const double depth = obs.top_frame.world_T_camera.translation().z() - mean_top;
  out.marks = observe::DetectMarks(obs.top_frame, depth, o.marks);
  std::vector<std::vector<Eigen::Vector3d>> marks_of(P.size());
  std::vector<std::size_t> by_height(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) by_height[i] = i;
  std::sort(by_height.begin(), by_height.end(),
            [&](std::size_t a, std::size_t b) { return P[a].top_height > P[b].top_height; });
  for (const auto& m : out.marks) {
    for (std::size_t i : by_height) {
      const Eigen::Vector3d w = observe::PixelOnPlane(obs.top_frame, m.pixel, P[i].top_height);
      if (DistanceOutside(P[i].top, w.head<2>()) <= o.mark_on_top_margin_m) {
        marks_of[i].push_back(w);
        break;
      }
    }
  }

  model::Model& m = out.model;
  m.scene = scene_name;
  m.version = 1;
  m.complete = false;
  m.nodes = {model::Node::Floor(), model::Node::FreeSpace()};
  std::vector<bool> carries(P.size(), false);
  for (const auto& p : P)
    if (p.parent >= 0) carries[p.parent] = true;
  for (std::size_t i = 0; i < P.size(); ++i) {
    model::Node n;
    n.id = ObjectId(i);
    n.kind = model::NodeKind::kObject;
    n.centroid = P[i].centroid;
    n.bbox_min = P[i].bbox_min;
    n.bbox_max = P[i].bbox_max;
    n.top_height = P[i].top_height;
    n.volume = P[i].volume;
    n.footprint = P[i].footprint;
    n.markers = marks_of[i];
    m.nodes.push_back(n);
  }
  for (std::size_t i = 0; i < P.size(); ++i) {
    model::Arc a =
        model::Arc::Support(P[i].parent < 0 ? model::kFloorId : ObjectId(P[i].parent), ObjectId(i));
    a.constraint.type = ConstraintType::kUnknown;
    a.constraint.confidence = 0.0;
    a.constraint.reason = "not pushed yet";
    a.contact_height = P[i].base_height;
    a.contact_polygon = P[i].contact;
    a.free_space = parts.value->free_space[i];
    m.arcs.push_back(a);
  }
  for (const auto& [a, b] : parts.value->adjacent)
    m.arcs.push_back(model::Arc::Adjacent(ObjectId(a), ObjectId(b)));
  for (std::size_t i = 0; i < P.size(); ++i)
    if (!carries[i]) m.arcs.push_back(model::Arc::Free(ObjectId(i)));
  try {
    model::ValidateModel(m, "scan");
  } catch (const FormatError& e) {
    return R::Fail(std::string("scan: internal error, the initial model breaks a rule: ") +
                   e.what());
  }
  out.volume = std::move(*vol.value);
  out.parts = std::move(*parts.value);
  return R::Ok(std::move(out));
}

}  // namespace hv::scan
