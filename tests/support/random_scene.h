#pragma once
// A seeded generator of valid hv-scene/1 scenes: stacks, neighbours that
// touch, boxes and cylinders at several yaws, every constraint class. Used by
// round-trip tests now and by the accuracy evaluations of later stages.

#include <cstdint>

#include "devices/scene/scene.h"

namespace hv::testing {

struct RandomSceneOptions {
  int max_floor_objects = 4;          ///< 1..max objects standing on the floor
  double stack_probability = 0.5;     ///< chance that a floor object carries another
  double touching_probability = 0.3;  ///< chance that a neighbour is placed touching
};

/// The same seed always gives the same scene.
scene::Scene RandomScene(std::uint64_t seed, const RandomSceneOptions& options = {});

}  // namespace hv::testing
