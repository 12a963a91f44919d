#pragma once
// The virtual space of the paper's section 6.3: an hv-model/1 graph as a
// Simbody system that a person handles through a force-feedback device.
// Simbody stays inside the .cc.
//
// Each object is a body mobilised relative to what supports it, so it rides
// on its carrier (the same mapping as the emulated tabletop):
//   free    -> Planar (theta, x, y) on the parent's top, with friction
//   bounded -> Planar with stops at the observed limits
//   rail    -> Slider along the direction, stops at the observed limits
//   axis    -> Pin about the vertical axis through the centre
//   fixed   -> Weld; unknown -> Weld too (nothing learned, nothing allowed)
// A free object with an arc to FREE (nothing stands on it) gets six degrees
// of freedom instead: it rests on its parent's top through penalty contact
// and can be lifted. Friction with the parent is regularised Coulomb over a
// grid of patches under the footprint (so an off-centre drag turns what it
// slides). Objects do not collide with their siblings (not modelled yet).
//
// Physical values the model leaves null get documented defaults
// (SimDefaults); `bodies()` says which were used.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/constraint_type.h"
#include "solver/model/model.h"
#include "solver/model/physical_defaults.h"

namespace hv::sim {

struct SimDefaults {
  /// Mass when the model has none: volume x density (wood, cardboard).
  double density_kg_m3 = model::kDefaultDensityKgM3;
  /// Friction with the parent when the model has neither `friction` nor a
  /// measured `friction_weight_n`.
  double friction = model::kDefaultFriction;
};

/// Semi-explicit Euler at a fixed step is the default: one step per haptic
/// tick, its cost the same every tick, and stable at 1 ms for every stiffness
/// here (stops, resting contact, the coupling). Runge-Kutta-Merson with error
/// control (accuracy 1e-4) is there to compare against (hvbench sim).
enum class Integrator { kSemiExplicitEuler, kRungeKuttaMerson };

/// The hand's coupling to the grasped object (virtual coupling).
struct Coupling {
  double stiffness_n_m = 500.0;
  double damping_ns_m = 5.0;
};

struct BodyInfo {
  std::string id, parent;
  ConstraintType type = ConstraintType::kUnknown;
  bool liftable = false;  ///< six degrees of freedom (an arc to FREE)
  double mass_kg = 0.0;
  bool mass_default = false;  ///< from volume x density, not the model
  double friction = 0.0;
  std::string friction_source;  ///< "model", "friction_weight_n" or "default"
};

struct BodyPose {
  std::string id;
  double x = 0.0, y = 0.0, z = 0.0;  ///< where the node's centroid is now, world
  double yaw = 0.0;                  ///< rad, turned since the model's pose
};

class VirtualSpace {
 public:
  /// `step_s`: the fixed integration step (at most 1 ms for stability).
  /// @throws std::invalid_argument naming the node when the model cannot be
  ///         simulated (an object without a support arc, a cycle, a
  ///         degenerate footprint).
  VirtualSpace(const model::Model& model, double step_s = 0.001, const SimDefaults& defaults = {},
               Integrator integrator = Integrator::kSemiExplicitEuler);
  ~VirtualSpace();
  VirtualSpace(const VirtualSpace&) = delete;
  VirtualSpace& operator=(const VirtualSpace&) = delete;

  /// Closes the hand on the object under `point`: the highest one whose
  /// footprint contains it and whose base is below it. Returns its id, or
  /// nullopt when there is none (the hand then moves alone).
  std::optional<std::string> Grasp(const Eigen::Vector3d& point, const Coupling& coupling);
  void Release();

  /// Advances one step with the hand at `hand` moving at `hand_velocity`
  /// (world). Returns the coupling force on the grasped object: the device
  /// renders its opposite.
  Eigen::Vector3d Step(const Eigen::Vector3d& hand, const Eigen::Vector3d& hand_velocity);

  std::vector<BodyPose> Poses() const;
  const std::vector<BodyInfo>& bodies() const;
  double time_s() const;
  double step_s() const;
  const std::string& scene() const;
  std::int64_t version() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hv::sim
