#pragma once
// Regularised Coulomb friction, shared by the emulated tabletop and the
// virtual space (hvsim): -mu_n v / sqrt(|v|^2 + v_r^2). Its slope at rest,
// mu_n / v_r, acts as a damper; an explicit step is stable only while
// slope * step / mass stays below 2, so v_r grows where the normal force is
// large for the mass it acts on.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace hv::physics {

inline constexpr double kFrictionRegularisationM_S = 0.005;
inline constexpr double kFrictionStability = 0.5;  // slope * step / mass at most this

/// `v`: the sliding velocity (2-D in the contact plane, or 3-D already
/// projected onto it); `mass`: what the force acts on; `step_s`: the
/// integrator's fixed step.
template <class Vector>
Vector RegularisedFriction(double mu_n, const Vector& v, double mass, double step_s) {
  const double v_r =
      std::max(kFrictionRegularisationM_S, mu_n * step_s / (kFrictionStability * mass));
  return -mu_n * v / std::sqrt(v.squaredNorm() + v_r * v_r);
}

}  // namespace hv::physics
