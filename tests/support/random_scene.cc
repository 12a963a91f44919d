#include "tests/support/random_scene.h"

#include <cmath>
#include <random>
#include <string>

namespace hv::testing {
namespace {

using scene::Scene;
using scene::SceneObject;
using scene::Shape;

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// Radius of the disk that holds the object's footprint.
double BoundingRadius(const Shape& s) {
  return s.type == Shape::Type::kCylinder ? s.radius : 0.5 * s.box_size.head<2>().norm();
}

Shape RandomShape(std::mt19937_64& rng, double max_half_extent) {
  if (Uniform(rng, 0, 1) < 0.4) {
    return Shape::Cylinder(Uniform(rng, 0.02, max_half_extent), Uniform(rng, 0.01, 0.08));
  }
  return Shape::Box(Uniform(rng, 0.03, 2 * max_half_extent),
                    Uniform(rng, 0.03, 2 * max_half_extent), Uniform(rng, 0.01, 0.06));
}

void RandomConstraint(std::mt19937_64& rng, SceneObject* o) {
  const int pick = std::uniform_int_distribution<int>(0, 4)(rng);
  o->constraint = {};
  switch (pick) {
    case 0:
      o->constraint.type = ConstraintType::kFree;
      break;
    case 1:
      o->constraint.type = ConstraintType::kBounded;
      o->constraint.bounded_x = {-Uniform(rng, 0.0, 0.02), Uniform(rng, 0.0, 0.02)};
      o->constraint.bounded_y = {-Uniform(rng, 0.0, 0.02), Uniform(rng, 0.0, 0.02)};
      break;
    case 2: {
      o->constraint.type = ConstraintType::kRail;
      const double a = Uniform(rng, -M_PI, M_PI);
      o->constraint.rail_direction = {std::cos(a), std::sin(a)};
      if (Uniform(rng, 0, 1) < 0.7)
        o->constraint.rail_limits = Interval{-Uniform(rng, 0, 0.05), Uniform(rng, 0, 0.08)};
      break;
    }
    case 3:
      o->constraint.type = ConstraintType::kAxis;
      if (Uniform(rng, 0, 1) < 0.3)
        o->constraint.axis_center = Eigen::Vector2d(o->pose.x, o->pose.y);
      break;
    default:
      o->constraint.type = ConstraintType::kFixed;
      break;
  }
}

}  // namespace

Scene RandomScene(std::uint64_t seed, const RandomSceneOptions& options) {
  std::mt19937_64 rng(seed);
  Scene s;
  s.name = "random-" + std::to_string(seed);
  s.floor.size = {0.6, 0.6};
  s.floor.friction = Uniform(rng, 0.3, 0.6);
  s.seed = static_cast<std::int64_t>(seed % 1000000);

  // Floor objects in the cells of a 2 x 2 grid, each inside a 0.3 m cell so
  // that separate cells never overlap; a neighbour may be pushed against the
  // previous object within the same row to make adjacent pairs.
  const int n_floor =
      std::uniform_int_distribution<int>(1, std::max(1, options.max_floor_objects))(rng);
  int next_id = 0;
  for (int cell = 0; cell < n_floor && cell < 4; ++cell) {
    SceneObject o;
    o.id = "obj" + std::to_string(next_id++);
    o.shape = RandomShape(rng, 0.06);
    const double cx = (cell % 2 == 0 ? -0.15 : 0.15), cy = (cell / 2 == 0 ? -0.15 : 0.15);
    const double slack = 0.15 - BoundingRadius(o.shape) - 0.001;
    o.pose = {cx + Uniform(rng, -slack, slack) * 0.5, cy + Uniform(rng, -slack, slack) * 0.5,
              Uniform(rng, -M_PI, M_PI)};
    o.mass = Uniform(rng, 0.05, 1.0);
    o.friction = Uniform(rng, 0.2, 0.6);
    RandomConstraint(rng, &o);
    s.objects.push_back(o);

    // A touching neighbour: an axis-aligned box face to face in +x.
    if (Uniform(rng, 0, 1) < options.touching_probability && o.shape.type == Shape::Type::kBox) {
      SceneObject& base = s.objects.back();
      base.pose.yaw = 0.0;
      base.pose.x = cx - 0.06;
      base.pose.y = cy;
      // An axis through its centre moves with it (it was set at the old pose).
      if (base.constraint.axis_center)
        base.constraint.axis_center = Eigen::Vector2d(base.pose.x, base.pose.y);
      SceneObject n;
      n.id = "obj" + std::to_string(next_id++);
      n.shape =
          Shape::Box(Uniform(rng, 0.02, 0.05), base.shape.box_size.y(), Uniform(rng, 0.01, 0.06));
      n.pose = {base.pose.x + 0.5 * (base.shape.box_size.x() + n.shape.box_size.x()), cy, 0.0};
      n.mass = Uniform(rng, 0.05, 0.5);
      n.constraint.type = ConstraintType::kFree;
      s.objects.push_back(n);
      continue;
    }

    // A stack: a smaller object whose centre lies on this one's top face.
    if (Uniform(rng, 0, 1) < options.stack_probability) {
      const SceneObject& base = s.objects.back();
      SceneObject top;
      top.id = "obj" + std::to_string(next_id++);
      top.on = base.id;
      top.shape = RandomShape(rng, 0.03);
      const double reach = 0.5 * std::min(base.shape.type == Shape::Type::kBox
                                              ? base.shape.box_size.head<2>().minCoeff()
                                              : base.shape.radius * std::sqrt(2.0),
                                          0.04);
      const double c = std::cos(base.pose.yaw), sn = std::sin(base.pose.yaw);
      const double lx = Uniform(rng, -reach, reach) * 0.5, ly = Uniform(rng, -reach, reach) * 0.5;
      top.pose = {base.pose.x + c * lx - sn * ly, base.pose.y + sn * lx + c * ly,
                  Uniform(rng, -M_PI, M_PI)};
      top.mass = Uniform(rng, 0.02, 0.3);
      RandomConstraint(rng, &top);
      s.objects.push_back(top);
    }
  }
  return s;
}

}  // namespace hv::testing
