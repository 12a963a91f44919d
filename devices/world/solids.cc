#include "devices/world/solids.h"

#include "devices/scene/markers.h"

#include <cmath>
#include <limits>

namespace hv::world {
namespace {

constexpr double kMinDistanceM = 1e-9;

// Slab test against the box [-h.x, h.x] x [-h.y, h.y] x [0, height] in the body frame.
std::optional<RayHit> HitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                             const Eigen::Vector3d& size) {
  const Eigen::Vector3d lo(-size.x() / 2, -size.y() / 2, 0.0),
      hi(size.x() / 2, size.y() / 2, size.z());
  double t_near = -std::numeric_limits<double>::infinity(),
         t_far = std::numeric_limits<double>::infinity();
  int axis_near = -1;
  double sign_near = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return std::nullopt;
      continue;
    }
    double t1 = (lo[a] - o[a]) / d[a], t2 = (hi[a] - o[a]) / d[a];
    double s = -1.0;  // entering through the low face
    if (t1 > t2) {
      std::swap(t1, t2);
      s = 1.0;
    }
    if (t1 > t_near) {
      t_near = t1;
      axis_near = a;
      sign_near = s;
    }
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_near < kMinDistanceM || axis_near < 0) return std::nullopt;
  RayHit h;
  h.distance = t_near;
  h.normal = Eigen::Vector3d::Zero();
  h.normal[axis_near] = sign_near;
  return h;
}

// Upright cylinder of radius r from z = 0 to z = height, in the body frame.
std::optional<RayHit> HitCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r,
                                  double height) {
  std::optional<RayHit> best;
  auto consider = [&](double t, const Eigen::Vector3d& n) {
    if (t > kMinDistanceM && (!best || t < best->distance)) best = RayHit{t, -1, n};
  };
  // Side: |(o + t d)_xy| = r.
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-15) {
    const double b = 2 * (o.x() * d.x() + o.y() * d.y());
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      for (double t : {(-b - std::sqrt(disc)) / (2 * a), (-b + std::sqrt(disc)) / (2 * a)}) {
        const Eigen::Vector3d p = o + t * d;
        if (p.z() >= 0.0 && p.z() <= height)
          consider(t, Eigen::Vector3d(p.x(), p.y(), 0).normalized());
      }
    }
  }
  // Caps.
  if (std::abs(d.z()) > 1e-15) {
    for (double zc : {0.0, height}) {
      const double t = (zc - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      if (p.head<2>().squaredNorm() <= r * r)
        consider(t, Eigen::Vector3d(0, 0, zc > 0 ? 1.0 : -1.0));
    }
  }
  return best;
}

}  // namespace

Snapshot SnapshotAtRest(const scene::Scene& s) {
  Snapshot w;
  w.floor_size = s.floor.size;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const auto& o = s.objects[i];
    Solid solid;
    solid.id = o.id;
    solid.shape = o.shape;
    solid.world_T_body = Eigen::Translation3d(o.pose.x, o.pose.y, s.BaseHeight(i)) *
                         Eigen::AngleAxisd(o.pose.yaw, Eigen::Vector3d::UnitZ());
    solid.top_marks = scene::MarkPositions(s, i);
    w.solids.push_back(solid);
  }
  return w;
}

RayCaster::RayCaster(const Snapshot& world) : world_(world) {
  body_T_world_.reserve(world.solids.size());
  for (const Solid& s : world.solids) body_T_world_.push_back(s.world_T_body.inverse());
  for (std::size_t i = 0; i < world.solids.size(); ++i) all_.push_back(static_cast<int>(i));
}

std::array<Eigen::Vector3d, 8> RayCaster::BoundingCorners(int i) const {
  const Solid& s = world_.solids[i];
  const bool box = s.shape.type == scene::Shape::Type::kBox;
  const double hx = box ? s.shape.box_size.x() / 2 : s.shape.radius;
  const double hy = box ? s.shape.box_size.y() / 2 : s.shape.radius;
  const double h = s.shape.Height();
  std::array<Eigen::Vector3d, 8> out;
  for (int k = 0; k < 8; ++k) {
    out[k] = s.world_T_body * Eigen::Vector3d(k & 1 ? hx : -hx, k & 2 ? hy : -hy, k & 4 ? h : 0.0);
  }
  return out;
}

std::optional<RayHit> RayCaster::Cast(const Eigen::Vector3d& origin,
                                      const Eigen::Vector3d& direction) const {
  return CastAmong(origin, direction, all_.data(), static_cast<int>(all_.size()));
}

std::optional<RayHit> RayCaster::CastAmong(const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& direction, const int* solids,
                                           int count) const {
  const Snapshot& world = world_;
  std::optional<RayHit> best;
  // The floor's top, within its extent.
  if (std::abs(direction.z()) > 1e-15) {
    const double t = -origin.z() / direction.z();
    const Eigen::Vector3d p = origin + t * direction;
    if (t > kMinDistanceM && std::abs(p.x()) <= world.floor_size.x() / 2 &&
        std::abs(p.y()) <= world.floor_size.y() / 2) {
      best = RayHit{t, -1, Eigen::Vector3d(0, 0, origin.z() > 0 ? 1.0 : -1.0)};
    }
  }
  for (int k = 0; k < count; ++k) {
    const int i = solids[k];
    const Solid& s = world.solids[i];
    const Eigen::Vector3d o = body_T_world_[i] * origin;
    const Eigen::Vector3d d = body_T_world_[i].linear() * direction;
    const auto hit = s.shape.type == scene::Shape::Type::kBox
                         ? HitBox(o, d, s.shape.box_size)
                         : HitCylinder(o, d, s.shape.radius, s.shape.cylinder_height);
    if (hit && (!best || hit->distance < best->distance)) {
      best = RayHit{hit->distance, i, s.world_T_body.linear() * hit->normal};
    }
  }
  return best;
}

}  // namespace hv::world
