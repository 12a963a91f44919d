#pragma once
// What the consumers of a model (the simulator, the URDF and SDF exports)
// assume where the model has no measured value. One place, documented in
// docs/simulator.md, so that every consumer assumes the same.

namespace hv::model {

/// Mass from the observed volume when the model has none (wood, cardboard).
inline constexpr double kDefaultDensityKgM3 = 600.0;
/// Friction with the parent when neither `friction` nor `friction_weight_n` is known.
inline constexpr double kDefaultFriction = 0.4;
inline constexpr double kGravityM_S2 = 9.81;

}  // namespace hv::model
