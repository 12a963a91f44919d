#include "tests/support/truth.h"

#include <algorithm>
#include <cmath>

namespace hv::testing {

double SignedDistanceToSolid(const world::Solid& s, const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d p = s.world_T_body.inverse() * p_world;
  if (s.shape.type == scene::Shape::Type::kBox) {
    const Eigen::Vector3d c(0, 0, s.shape.box_size.z() / 2);
    const Eigen::Vector3d q = (p - c).cwiseAbs() - s.shape.box_size / 2;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }
  const double h = s.shape.cylinder_height;
  const Eigen::Vector2d q(p.head<2>().norm() - s.shape.radius, std::abs(p.z() - h / 2) - h / 2);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

double BodyIoU(const carve::Volume& v, const world::Snapshot& truth) {
  std::size_t inter = 0, uni = 0;
  for (int k = 0; k < v.nz(); ++k) {
    for (int j = 0; j < v.ny(); ++j) {
      for (int i = 0; i < v.nx(); ++i) {
        const Eigen::Vector3d c = v.Centre(i, j, k);
        bool inside = false;
        for (const auto& s : truth.solids) inside = inside || SignedDistanceToSolid(s, c) < 0;
        const bool body = carve::IsBody(v.at(i, j, k));
        inter += inside && body;
        uni += inside || body;
      }
    }
  }
  return uni ? static_cast<double>(inter) / uni : 1.0;
}

}  // namespace hv::testing
