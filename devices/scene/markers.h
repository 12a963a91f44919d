#pragma once
// Where the marks are painted on each object's top face: the list the scene
// gives, or for "auto" four marks spread over the part of the top that no
// child covers.

#include <vector>

#include <Eigen/Core>

#include "devices/scene/scene.h"

namespace hv::scene {

inline constexpr double kMarkDiameterM = 0.005;  ///< the paper's 5 mm marks
inline constexpr int kAutoMarkCount = 4;

/// Mark centres in the object's top-face frame (origin at its footprint
/// centre, axes turned by its yaw). @pre a valid scene.
std::vector<Eigen::Vector2d> MarkPositions(const Scene& scene, std::size_t object);

}  // namespace hv::scene
