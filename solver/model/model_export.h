#pragma once
// The model for other simulators: URDF (ROS, Gazebo classic, PyBullet,
// MuJoCo's importer) and SDF 1.7 (Gazebo). Links are the objects, each a box
// of its observed bounding box with the mass and inertia of that box (the
// model's mass, else volume x kDefaultDensityKgM3); joints are the support
// arcs:
//   URDF: free, bounded -> planar; rail -> prismatic with the observed limits;
//         axis -> continuous (a revolute joint without limits) at the centre;
//         fixed, unknown -> fixed.
//   SDF:  rail -> prismatic; axis -> revolute without limits; fixed, unknown
//         -> fixed; free and bounded objects are floating links (SDF has no
//         planar joint): they rest on what carries them, with its friction.
// What a format cannot say (bounded limits, adjacency, the evidence) is
// written as a comment beside the element.

#include <string>

#include "solver/model/model.h"

namespace hv::model {

/// @throws std::invalid_argument naming the node when an object has no support arc.
std::string ModelToUrdf(const Model& model);
std::string ModelToSdf(const Model& model);

}  // namespace hv::model
