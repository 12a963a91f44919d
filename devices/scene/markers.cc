#include "devices/scene/markers.h"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace hv::scene {
namespace {

constexpr double kEdgeMarginM = 0.006;   // a whole mark plus a little, inside the edge
constexpr double kChildMarginM = 0.006;  // clear of what stands on the top
constexpr double kCandidateSpacingM = 0.002;

}  // namespace

std::vector<Eigen::Vector2d> MarkPositions(const Scene& s, std::size_t i) {
  const SceneObject& o = s.objects.at(i);
  if (!o.markers.automatic) return o.markers.points;

  const Footprint top = o.shape.FootprintAt({0, 0}, 0);
  // Children's footprints in this object's top-face frame.
  std::vector<Footprint> children;
  const Eigen::Rotation2Dd to_local(-o.pose.yaw);
  for (std::size_t j = 0; j < s.objects.size(); ++j) {
    const SceneObject& c = s.objects[j];
    if (c.on != o.id) continue;
    const Eigen::Vector2d centre =
        to_local * Eigen::Vector2d(c.pose.x - o.pose.x, c.pose.y - o.pose.y);
    children.push_back(c.shape.FootprintAt(centre, c.pose.yaw - o.pose.yaw));
  }
  const double reach = o.shape.type == Shape::Type::kCylinder
                           ? o.shape.radius
                           : 0.5 * o.shape.box_size.head<2>().maxCoeff();
  std::vector<Eigen::Vector2d> candidates;
  for (double x = -reach; x <= reach; x += kCandidateSpacingM) {
    for (double y = -reach; y <= reach; y += kCandidateSpacingM) {
      const Eigen::Vector2d p(x, y);
      // Inside the top by the margin: a disk of that radius fits.
      if (SignedSeparation(Footprint::Disk(p, kEdgeMarginM), top) > -2 * kEdgeMarginM) continue;
      bool covered = false;
      for (const auto& c : children)
        covered = covered || SignedSeparation(Footprint::Disk(p, kChildMarginM), c) < 0;
      if (!covered) candidates.push_back(p);
    }
  }
  // Farthest-point sampling from the point farthest from the centre: the
  // marks spread as widely as the free top allows, which conditions the
  // motion estimate best.
  std::vector<Eigen::Vector2d> marks;
  while (static_cast<int>(marks.size()) < kAutoMarkCount && !candidates.empty()) {
    double best = -1;
    std::size_t best_k = 0;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      double d = std::numeric_limits<double>::infinity();
      if (marks.empty()) d = candidates[k].norm();
      for (const auto& m : marks) d = std::min(d, (candidates[k] - m).norm());
      if (d > best + 1e-12) {
        best = d;
        best_k = k;
      }
    }
    if (!marks.empty() && best < kMarkDiameterM * 2) break;  // no room for another distinct mark
    marks.push_back(candidates[best_k]);
  }
  return marks;
}

}  // namespace hv::scene
