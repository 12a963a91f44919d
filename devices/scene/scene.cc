#include "devices/scene/scene.h"

#include <cmath>
#include <tuple>

#include "solver/core/check.h"

namespace hv::scene {

Shape Shape::Box(double sx, double sy, double sz) {
  Shape s;
  s.type = Type::kBox;
  s.box_size = {sx, sy, sz};
  return s;
}

Shape Shape::Cylinder(double radius, double height) {
  Shape s;
  s.type = Type::kCylinder;
  s.radius = radius;
  s.cylinder_height = height;
  return s;
}

double Shape::Volume() const {
  return type == Type::kBox ? box_size.prod() : M_PI * radius * radius * cylinder_height;
}

Footprint Shape::FootprintAt(const Eigen::Vector2d& center, double yaw) const {
  if (type == Type::kCylinder) return Footprint::Disk(center, radius);
  return Footprint::Rectangle(center, yaw, 0.5 * box_size.head<2>());
}

bool Shape::operator==(const Shape& o) const {
  if (type != o.type) return false;
  return type == Type::kBox ? box_size == o.box_size
                            : radius == o.radius && cylinder_height == o.cylinder_height;
}

bool TrueConstraint::operator==(const TrueConstraint& o) const {
  if (type != o.type) return false;
  switch (type) {
    case ConstraintType::kBounded:
      return bounded_x == o.bounded_x && bounded_y == o.bounded_y;
    case ConstraintType::kRail:
      return rail_direction == o.rail_direction && rail_limits == o.rail_limits;
    case ConstraintType::kAxis:
      return axis_center == o.axis_center;
    default:
      return true;
  }
}

bool Markers::operator==(const Markers& o) const {
  return automatic == o.automatic && (automatic || points == o.points);
}

bool SceneObject::operator==(const SceneObject& o) const {
  return id == o.id && shape == o.shape && on == o.on && pose == o.pose && mass == o.mass &&
         friction == o.friction && constraint == o.constraint && markers == o.markers;
}

bool RangeSensorSettings::operator==(const RangeSensorSettings& o) const {
  return std::tie(width, height, noise_m, dropout) ==
         std::tie(o.width, o.height, o.noise_m, o.dropout);
}

bool CameraSettings::operator==(const CameraSettings& o) const {
  return std::tie(width, height, noise_dn, blur_px) ==
         std::tie(o.width, o.height, o.noise_dn, o.blur_px);
}

bool ManipulatorSettings::operator==(const ManipulatorSettings& o) const {
  return std::tie(max_force_n, push_distance_m, push_speed_m_s) ==
         std::tie(o.max_force_n, o.push_distance_m, o.push_speed_m_s);
}

bool DeviceFaults::Any() const { return !(*this == DeviceFaults{}); }

bool DeviceFaults::operator==(const DeviceFaults& o) const {
  return std::tie(occluded_marks, slipping_finger, range_sensor_timeout, camera_timeout,
                  manipulator_timeout) == std::tie(o.occluded_marks, o.slipping_finger,
                                                   o.range_sensor_timeout, o.camera_timeout,
                                                   o.manipulator_timeout);
}

bool DeviceSettings::operator==(const DeviceSettings& o) const {
  return range_sensor == o.range_sensor && camera == o.camera && manipulator == o.manipulator &&
         faults == o.faults;
}

bool Scene::operator==(const Scene& o) const {
  return name == o.name && floor == o.floor && objects == o.objects && devices == o.devices &&
         seed == o.seed;
}

std::optional<std::size_t> Scene::IndexOf(const std::string& id) const {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].id == id) return i;
  }
  return std::nullopt;
}

double Scene::FrictionOf(std::size_t i) const {
  HV_DEMAND(i < objects.size(), "object index " << i << " of " << objects.size());
  return objects[i].friction.value_or(floor.friction);
}

double Scene::BaseHeight(std::size_t i) const {
  double z = 0.0;
  // Walk up the support chain; a valid scene has no cycles, so this ends
  // within objects.size() steps.
  std::size_t steps = 0;
  for (auto parent = IndexOf(objects.at(i).on); parent; parent = IndexOf(objects[*parent].on)) {
    HV_DEMAND(++steps <= objects.size(), "cycle in the support chain of " << objects[i].id);
    z += objects[*parent].shape.Height();
  }
  return z;
}

Footprint Scene::FootprintOf(std::size_t i) const {
  const SceneObject& o = objects.at(i);
  return o.shape.FootprintAt({o.pose.x, o.pose.y}, o.pose.yaw);
}

Scene DefaultScene() {
  Scene s;
  s.name = "default";
  s.floor.size = {0.6, 0.6};
  s.floor.friction = 0.5;

  SceneObject saucer;
  saucer.id = "saucer";
  saucer.shape = Shape::Cylinder(0.07, 0.015);
  saucer.pose = {0.08, 0.06, 0.0};
  saucer.mass = 0.2;
  saucer.friction = 0.4;

  SceneObject cup;
  cup.id = "cup";
  cup.shape = Shape::Cylinder(0.04, 0.08);
  cup.on = "saucer";
  cup.pose = {0.08, 0.06, 0.0};
  cup.mass = 0.3;
  cup.friction = 0.3;
  cup.constraint.type = ConstraintType::kAxis;

  SceneObject block;
  block.id = "block";
  block.shape = Shape::Box(0.12, 0.06, 0.04);
  block.pose = {-0.1, -0.1, 0.3};
  block.mass = 0.25;
  block.friction = 0.4;

  s.objects = {saucer, cup, block};
  s.seed = 1;
  return s;
}

}  // namespace hv::scene
