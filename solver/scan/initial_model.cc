#include "solver/scan/initial_model.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "solver/core/format_error.h"
#include "solver/model/model_json.h"

namespace hv::scan {
namespace {

std::string ObjectId(std::size_t i) { return "o" + std::to_string(i + 1); }

// The top view's returns within a mark's radius of it tell its surface.
constexpr double kMarkRadiusForHeightM = 0.0025;

// The distance from p to a convex polygon, 0 inside.
double DistanceOutside(const Polygon2& poly, const Eigen::Vector2d& p) {
  if (poly.size() < 3) return INFINITY;
  if (PolygonContains(poly, p)) return 0.0;
  return decompose::ConvexDistance(poly, Polygon2{p});
}

// The top heights from the voxels are quantised to a voxel (2.3 mm); the
// top view's returns on each top give them to a fraction of a millimetre,
// which the camera needs to put the marks where they are (1 mm of height is
// 0.1% of scale at 1 m).
std::vector<double> RefinedTopHeights(const RangeImage& top_view,
                                      const std::vector<decompose::Part>& parts, double voxel) {
  std::vector<std::vector<double>> z(parts.size());
  const int w = top_view.intrinsics.width, h = top_view.intrinsics.height;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!top_view.HasReturn(u, v)) continue;
      const Eigen::Vector3d p = top_view.WorldPoint(u, v);
      // The highest top that holds the point, well inside its outline.
      int best = -1;
      for (std::size_t i = 0; i < parts.size(); ++i) {
        if (std::abs(p.z() - parts[i].top_height) > 1.5 * voxel) continue;
        if (parts[i].top.size() < 3 || !PolygonContains(parts[i].top, p.head<2>())) continue;
        if (decompose::ConvexDistance(parts[i].top, Polygon2{p.head<2>()}) > 0) continue;
        if (best < 0 || parts[i].top_height > parts[best].top_height) best = static_cast<int>(i);
      }
      if (best >= 0) z[best].push_back(p.z());
    }
  }
  std::vector<double> out(parts.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    out[i] = parts[i].top_height;
    if (z[i].size() < 20) continue;
    std::nth_element(z[i].begin(), z[i].begin() + z[i].size() / 2, z[i].end());
    out[i] = z[i][z[i].size() / 2];
  }
  return out;
}

// The median height of the top view's returns within `radius` (world x, y)
// of `p`, looked for around where `p` projects; nullopt when there are none.
std::optional<double> RangeHeightNear(const RangeImage& view, const Eigen::Vector3d& p,
                                      double radius) {
  const Eigen::Vector3d s = view.world_T_sensor.inverse() * p;
  if (!(s.z() > 0)) return std::nullopt;
  const PinholeIntrinsics& k = view.intrinsics;
  const int u0 = static_cast<int>(std::floor(k.fx * s.x() / s.z() + k.cx));
  const int v0 = static_cast<int>(std::floor(k.fy * s.y() / s.z() + k.cy));
  const int reach = static_cast<int>(std::ceil(radius * std::max(k.fx, k.fy) / s.z())) + 2;
  std::vector<double> z;
  for (int v = std::max(0, v0 - reach); v <= std::min(k.height - 1, v0 + reach); ++v) {
    for (int u = std::max(0, u0 - reach); u <= std::min(k.width - 1, u0 + reach); ++u) {
      if (!view.HasReturn(u, v)) continue;
      const Eigen::Vector3d q = view.WorldPoint(u, v);
      if ((q.head<2>() - p.head<2>()).norm() <= radius) z.push_back(q.z());
    }
  }
  if (z.empty()) return std::nullopt;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

}  // namespace

bool ScanOptions::IsValid(std::string* why) const {
  std::string w;
  auto bad = [&](const std::string& group) {
    if (why) *why = group + w;
    return false;
  };
  if (!volume.IsValid(&w)) return bad("volume: ");
  if (!decompose.IsValid(&w)) return bad("decompose: ");
  if (!top_steps.IsValid(&w)) return bad("");
  if (!marks.IsValid(&w)) return bad("marks: ");
  if (!(mark_on_top_margin_m >= 0)) {
    w = "mark_on_top_margin_m must be >= 0";
    return bad("");
  }
  return true;
}

Result<ScanOutput> ComputeScan(const ScanObservations& obs, const std::string& scene_name,
                               const ScanOptions& o) {
  using R = Result<ScanOutput>;
  std::string why;
  if (!o.IsValid(&why)) return R::Fail("scan: options: " + why);
  if (obs.views.empty()) return R::Fail("scan: no range image");
  std::vector<const RangeImage*> views;
  for (const auto& v : obs.views) views.push_back(&v);
  auto vol = carve::CarveVolume(views, o.volume);
  if (!vol.ok()) return R::Fail("scan: " + vol.error);
  auto parts = decompose::Decompose(*vol.value, o.volume.workspace_m, o.decompose);
  if (!parts.ok()) return R::Fail("scan: " + parts.error);

  ScanOutput out;
  {
    const RangeImage& top_view = obs.views[0];
    std::vector<Eigen::Vector3d> top_points;
    top_points.reserve(static_cast<std::size_t>(top_view.intrinsics.width) *
                       top_view.intrinsics.height);
    for (int v = 0; v < top_view.intrinsics.height; ++v)
      for (int u = 0; u < top_view.intrinsics.width; ++u)
        if (top_view.HasReturn(u, v)) top_points.push_back(top_view.WorldPoint(u, v));
    const double voxel = vol.value->voxel_m();
    out.top_steps = decompose::SplitFlushSteps(top_points, voxel, o.volume.workspace_m,
                                               o.decompose.adjacency_gap_voxels * voxel,
                                               o.top_steps, &*parts.value);
  }
  const auto& P = parts.value->parts;
  const std::vector<double> top = RefinedTopHeights(obs.views[0], P, vol.value->voxel_m());
  // Marks: each goes to the highest top whose outline holds it at that height.
  double mean_top = 0;
  for (double t : top) mean_top += t;
  mean_top /= P.size();
  const double depth = obs.top_frame.world_T_camera.translation().z() - mean_top;
  out.marks = observe::DetectMarks(obs.top_frame, depth, o.marks);
  std::vector<std::vector<Eigen::Vector3d>> marks_of(P.size());
  std::vector<std::size_t> by_height(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) by_height[i] = i;
  std::sort(by_height.begin(), by_height.end(),
            [&](std::size_t a, std::size_t b) { return top[a] > top[b]; });
  // A carving hull reaches past its object (shadows, the voxel size), so a
  // mark beside a taller object can lie inside the taller one's hull: a low
  // box's mark beside its taller flush neighbour, a carrier's beside its
  // child. Taken as the taller one's, it is off by the parallax of the height
  // difference and moves with the other body (random-29: two such marks
  // split a box that moved as one). The top view says which surface is under
  // the mark: a hull counts only where its top's height is what the returns
  // within a mark's radius say (within 1.5 voxels, as for the refined
  // heights). A mark no agreeing hull holds, or with no returns under it,
  // goes to the highest hull that holds it, as before.
  const double band = 1.5 * vol.value->voxel_m();
  for (const auto& m : out.marks) {
    // (part, the mark on its top) for the highest holder and the agreeing one
    std::optional<std::pair<std::size_t, Eigen::Vector3d>> holder, agreeing;
    for (std::size_t i : by_height) {
      const Eigen::Vector3d w = observe::PixelOnPlane(obs.top_frame, m.pixel, top[i]);
      if (DistanceOutside(P[i].top, w.head<2>()) > o.mark_on_top_margin_m) continue;
      if (!holder) holder.emplace(i, w);
      const auto z = RangeHeightNear(obs.views[0], w, kMarkRadiusForHeightM);
      if (!z) break;  // nothing under it to tell: the highest holder
      if (std::abs(*z - top[i]) <= band) {
        agreeing.emplace(i, w);
        break;
      }
    }
    if (const auto& taker = agreeing ? agreeing : holder)
      marks_of[taker->first].push_back(taker->second);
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
    n.bbox_max.z() = top[i];
    n.top_height = top[i];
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
