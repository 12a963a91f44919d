#include "clients/sim/virtual_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Simbody.h>

#include "devices/physics/friction.h"

namespace hv::sim {
namespace {

namespace st = SimTK;  // never `using namespace SimTK` beside Eigen

constexpr double kGravity = 9.81;
// Stops: stiff enough that a 20 N pull overruns a limit by 2 mm, soft
// enough to stay stable at a 1 ms explicit step for bodies down to 20 g.
constexpr double kStopStiffnessN_M = 1.0e4;
constexpr double kStopDissipationS_M = 1.0;
// Resting contact of a liftable object: it sinks 1 mm under its own weight
// (a natural frequency of 16 Hz, whatever its mass) and is damped at 0.7 of
// critical.
constexpr double kRestSinkM = 0.001;
constexpr double kRestDampingRatio = 0.7;
constexpr int kPatchGrid = 4;

Eigen::Vector3d ToEigen(const st::Vec3& v) { return {v[0], v[1], v[2]}; }
st::Vec3 ToSimTK(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct SimBody {
  BodyInfo info;
  int parent = -1;                       // body index; -1: the floor (Ground)
  Eigen::Vector3d origin;                // world at build: the node centroid xy, base z
  double height = 0.0;                   // base to top
  double centroid_z = 0.0;               // node centroid, body frame
  double normal_n = 0.0;                 // weight it and what it carries put on its parent
  Polygon2 outline;                      // footprint, body frame
  std::vector<Eigen::Vector2d> patches;  // body frame, under the footprint
  double rest_stiffness = 0.0, rest_damping = 0.0;  // per patch, liftable only
  st::MobilizedBody mobod;
};

}  // namespace

struct VirtualSpace::Impl {
  st::MultibodySystem system;
  st::SimbodyMatterSubsystem matter{system};
  st::GeneralForceSubsystem forces{system};
  std::vector<SimBody> bodies;
  std::vector<BodyInfo> infos;
  double step = 0.001;
  std::string scene;
  std::int64_t version = 0;
  std::unique_ptr<st::Integrator> integrator;

  // The hand, read by the force element at each evaluation.
  int grasped = -1;
  st::Vec3 grasp_station{0, 0, 0};  // body frame
  Coupling coupling;
  Eigen::Vector3d hand = Eigen::Vector3d::Zero(), hand_velocity = Eigen::Vector3d::Zero();
  mutable Eigen::Vector3d coupling_force = Eigen::Vector3d::Zero();
  // CalcForces' per-body poses, velocities and wrenches (no allocation per step).
  mutable std::vector<st::Transform> scratch_x;
  mutable std::vector<st::SpatialVec> scratch_v, scratch_f;

  const st::MobilizedBody& Mobod(int i) const {
    return i < 0 ? matter.getGround() : bodies[i].mobod;
  }
  st::MobilizedBody& UpdMobod(int i) { return i < 0 ? matter.updGround() : bodies[i].mobod; }

  void CalcForces(const st::State& s, st::Vector_<st::SpatialVec>& body_forces) const;
};

namespace {

class SpaceForces : public st::Force::Custom::Implementation {
 public:
  explicit SpaceForces(const VirtualSpace::Impl* impl) : impl_(impl) {}
  void calcForce(const st::State& s, st::Vector_<st::SpatialVec>& body_forces,
                 st::Vector_<st::Vec3>&, st::Vector&) const override {
    impl_->CalcForces(s, body_forces);
  }
  st::Real calcPotentialEnergy(const st::State&) const override { return 0; }

 private:
  const VirtualSpace::Impl* impl_;
};

std::vector<Eigen::Vector2d> PatchesUnder(const Polygon2& outline_body) {
  Eigen::Vector2d lo = outline_body.front(), hi = outline_body.front();
  for (const auto& p : outline_body) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::vector<Eigen::Vector2d> patches;
  for (int gx = 0; gx < kPatchGrid; ++gx)
    for (int gy = 0; gy < kPatchGrid; ++gy) {
      const Eigen::Vector2d p(lo.x() + (hi.x() - lo.x()) * (gx + 0.5) / kPatchGrid,
                              lo.y() + (hi.y() - lo.y()) * (gy + 0.5) / kPatchGrid);
      if (PolygonContains(outline_body, p)) patches.push_back(p);
    }
  if (patches.empty()) patches.push_back(Eigen::Vector2d::Zero());
  return patches;
}

}  // namespace

void VirtualSpace::Impl::CalcForces(const st::State& s,
                                    st::Vector_<st::SpatialVec>& body_forces) const {
  // Every pose and velocity once (Simbody's accessors cost more than the
  // arithmetic), then the patch forces summed into one wrench per body.
  const std::size_t n_bodies = bodies.size();
  std::vector<st::Transform>& X = scratch_x;
  std::vector<st::SpatialVec>&V = scratch_v, &F = scratch_f;
  X.resize(n_bodies + 1);
  V.resize(n_bodies + 1);
  F.assign(n_bodies + 1, st::SpatialVec(st::Vec3(0), st::Vec3(0)));
  for (std::size_t i = 0; i <= n_bodies; ++i) {
    const st::MobilizedBody& mb = Mobod(i < n_bodies ? static_cast<int>(i) : -1);
    X[i] = mb.getBodyTransform(s);
    V[i] = mb.getBodyVelocity(s);
  }
  auto slot = [&](int i) { return i < 0 ? n_bodies : static_cast<std::size_t>(i); };
  // Velocity of a world point moving with body k, and a force on it there.
  auto velocity = [&](std::size_t k, const st::Vec3& p) {
    return V[k][1] + V[k][0] % (p - X[k].p());
  };
  auto push = [&](std::size_t k, const st::Vec3& p, const st::Vec3& f) {
    F[k][0] += (p - X[k].p()) % f;
    F[k][1] += f;
  };
  for (std::size_t i = 0; i < n_bodies; ++i) {
    const SimBody& b = bodies[i];
    if (b.info.type == ConstraintType::kFixed || b.info.type == ConstraintType::kUnknown) continue;
    const std::size_t pk = slot(b.parent);
    // The contact plane is the parent's top: the child's inboard frame.
    const st::Transform& X_GP = X[pk];
    const st::Transform& X_GB = X[i];
    const st::Vec3 n = X_GP.R() * st::Vec3(0, 0, 1);
    const st::Vec3 plane_origin =
        X_GP *
        ToSimTK(b.origin - (b.parent < 0 ? Eigen::Vector3d::Zero() : bodies[b.parent].origin));
    const double patch_mass = b.info.mass_kg / b.patches.size();
    for (const auto& q : b.patches) {
      const st::Vec3 p = X_GB * st::Vec3(q.x(), q.y(), 0.0);
      const st::Vec3 v = velocity(i, p) - velocity(pk, p);
      double normal = b.normal_n / b.patches.size();
      if (b.info.liftable) {
        // Penalty contact with the top: pushes only, lets go when lifted.
        const double depth = -st::dot(p - plane_origin, n);
        normal = depth > 0 ? b.rest_stiffness * depth - b.rest_damping * st::dot(v, n) : 0.0;
        normal = std::max(0.0, normal);
        if (normal == 0.0) continue;
        push(i, p, normal * n);
        push(pk, p, -normal * n);
      }
      const Eigen::Vector3d v_t = ToEigen(v - st::dot(v, n) * n);
      const st::Vec3 f =
          ToSimTK(physics::RegularisedFriction(b.info.friction * normal, v_t, patch_mass, step));
      push(i, p, f);
      push(pk, p, -f);
    }
  }
  coupling_force.setZero();
  if (grasped >= 0) {
    const std::size_t g = static_cast<std::size_t>(grasped);
    const st::Vec3 p = X[g] * grasp_station;
    coupling_force = coupling.stiffness_n_m * (hand - ToEigen(p)) +
                     coupling.damping_ns_m * (hand_velocity - ToEigen(velocity(g, p)));
    push(g, p, ToSimTK(coupling_force));
  }
  for (std::size_t i = 0; i < n_bodies; ++i)
    body_forces[bodies[i].mobod.getMobilizedBodyIndex()] += F[i];
  // (What acts on the floor goes nowhere: Ground does not move.)
}

VirtualSpace::VirtualSpace(const model::Model& m, double step_s, const SimDefaults& d,
                           Integrator integrator)
    : impl_(std::make_unique<Impl>()) {
  Impl& x = *impl_;
  if (!(step_s > 0 && step_s <= 0.001))
    throw std::invalid_argument("step: must be in (0, 1 ms], got " + std::to_string(step_s));
  x.step = step_s;
  x.scene = m.scene;
  x.version = m.version;
  std::vector<const model::Node*> nodes;
  for (const auto& n : m.nodes)
    if (n.kind == model::NodeKind::kObject) nodes.push_back(&n);
  auto index_of = [&](const std::string& id) -> int {
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i]->id == id) return static_cast<int>(i);
    return -1;
  };
  x.bodies.resize(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const model::Node& n = *nodes[i];
    SimBody& b = x.bodies[i];
    const model::Arc* arc = m.SupportOf(n.id);
    if (!arc) throw std::invalid_argument("node " + n.id + ": no support arc");
    if (n.footprint.size() < 3 || !(n.top_height > 0))
      throw std::invalid_argument("node " + n.id + ": footprint or top height degenerate");
    b.info.id = n.id;
    b.info.parent = arc->parent;
    b.info.type = arc->constraint.type;
    b.parent = arc->parent == model::kFloorId ? -1 : index_of(arc->parent);
    if (arc->parent != model::kFloorId && b.parent < 0)
      throw std::invalid_argument("node " + n.id + ": parent " + arc->parent + " is not an object");
    const double base = arc->contact_height.value_or(n.bbox_min.z());
    b.height = n.top_height - base;
    if (!(b.height > 1e-4))
      throw std::invalid_argument("node " + n.id + ": top is not above its contact plane");
    const Eigen::Vector2d c = n.centroid.head<2>();
    b.origin = Eigen::Vector3d(c.x(), c.y(), base);
    b.centroid_z = n.centroid.z() - base;
    Polygon2 outline;
    for (const auto& p : n.footprint) outline.push_back(p - c);
    b.patches = PatchesUnder(outline);
    b.outline = outline;
    const double volume = n.volume > 0 ? n.volume : std::abs(SignedArea(outline)) * b.height;
    b.info.mass_default = !n.mass.has_value();
    b.info.mass_kg = n.mass.value_or(d.density_kg_m3 * volume);
    bool has_child = false;
    for (const auto& a : m.arcs)
      if (a.kind == model::ArcKind::kSupport && a.parent == n.id) has_child = true;
    bool to_free = false;
    for (const auto& a : m.arcs)
      if (a.kind == model::ArcKind::kFree && a.child == n.id) to_free = true;
    b.info.liftable = to_free && !has_child && b.info.type == ConstraintType::kFree;
  }
  // What each carries (its own weight and everything above it): the normal
  // force on its parent, and what a measured mu m g is divided by.
  std::vector<double> carried(nodes.size(), 0.0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    std::size_t hops = 0;
    for (int k = static_cast<int>(i); k >= 0; k = x.bodies[k].parent) {
      if (++hops > nodes.size()) throw std::invalid_argument("node " + nodes[i]->id + ": cycle");
      carried[k] += x.bodies[i].info.mass_kg;
    }
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    SimBody& b = x.bodies[i];
    b.normal_n = kGravity * carried[i];
    const model::Arc* arc = m.SupportOf(b.info.id);
    if (nodes[i]->friction) {
      b.info.friction = *nodes[i]->friction;
      b.info.friction_source = "model";
    } else if (arc->constraint.friction_weight_n && *arc->constraint.friction_weight_n > 0) {
      b.info.friction = *arc->constraint.friction_weight_n / b.normal_n;
      b.info.friction_source = "friction_weight_n";
    } else {
      b.info.friction = d.friction;
      b.info.friction_source = "default";
    }
    const double k_total = b.info.mass_kg * kGravity / kRestSinkM;
    b.rest_stiffness = k_total / b.patches.size();
    b.rest_damping = 2 * kRestDampingRatio * std::sqrt(k_total * b.info.mass_kg) / b.patches.size();
  }

  // Mobilisers, parents first. Body frames are world-aligned at the model's
  // pose, with their origin under the node centroid on the contact plane.
  std::vector<bool> built(nodes.size(), false);
  for (std::size_t done = 0; done < nodes.size();) {
    const std::size_t before = done;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      SimBody& b = x.bodies[i];
      if (built[i] || (b.parent >= 0 && !built[b.parent])) continue;
      const Eigen::Vector3d rel =
          b.origin - (b.parent < 0 ? Eigen::Vector3d::Zero() : x.bodies[b.parent].origin);
      const st::Vec3 com(0, 0, b.height / 2);
      const model::Node& n = *nodes[i];
      const Eigen::Vector2d half = 0.5 * (n.bbox_max - n.bbox_min).head<2>();
      const st::UnitInertia unit =
          st::UnitInertia::brick(std::max(half.x(), 1e-3), std::max(half.y(), 1e-3), b.height / 2);
      const st::Body::Rigid body(
          st::MassProperties(b.info.mass_kg, com, unit.shiftFromCentroid(-com)));
      st::MobilizedBody& parent = x.UpdMobod(b.parent);
      const st::Transform X_PF(ToSimTK(rel));
      const model::Constraint& k = m.SupportOf(b.info.id)->constraint;
      switch (b.info.type) {
        case ConstraintType::kFree:
          if (b.info.liftable) {
            b.mobod = st::MobilizedBody::Free(parent, X_PF, body, st::Transform());
            break;
          }
          [[fallthrough]];
        case ConstraintType::kBounded: {
          st::MobilizedBody::Planar planar(parent, X_PF, body, st::Transform());
          if (b.info.type == ConstraintType::kBounded) {
            st::Force::MobilityLinearStop(x.forces, planar, st::MobilizerQIndex(1),
                                          kStopStiffnessN_M, kStopDissipationS_M, k.limits_x.lo,
                                          k.limits_x.hi);
            st::Force::MobilityLinearStop(x.forces, planar, st::MobilizerQIndex(2),
                                          kStopStiffnessN_M, kStopDissipationS_M, k.limits_y.lo,
                                          k.limits_y.hi);
          }
          b.mobod = planar;
          break;
        }
        case ConstraintType::kRail: {
          const double alpha = std::atan2(k.direction.y(), k.direction.x());
          const st::Rotation turn(alpha, st::ZAxis);
          st::MobilizedBody::Slider slider(parent, st::Transform(turn, ToSimTK(rel)), body,
                                           st::Transform(turn));
          if (k.rail_limits)
            st::Force::MobilityLinearStop(x.forces, slider, st::MobilizerQIndex(0),
                                          kStopStiffnessN_M, kStopDissipationS_M, k.rail_limits->lo,
                                          k.rail_limits->hi);
          b.mobod = slider;
          break;
        }
        case ConstraintType::kAxis: {
          const Eigen::Vector3d centre(k.center.x(), k.center.y(), b.origin.z());
          const Eigen::Vector3d in_parent =
              centre - (b.parent < 0 ? Eigen::Vector3d::Zero() : x.bodies[b.parent].origin);
          b.mobod = st::MobilizedBody::Pin(parent, st::Transform(ToSimTK(in_parent)), body,
                                           st::Transform(ToSimTK(centre - b.origin)));
          break;
        }
        case ConstraintType::kFixed:
        case ConstraintType::kUnknown:
          b.mobod = st::MobilizedBody::Weld(parent, X_PF, body, st::Transform());
          break;
      }
      built[i] = true;
      ++done;
    }
    if (done == before) throw std::invalid_argument("the support arcs do not form a tree");
  }
  st::Force::Gravity(x.forces, x.matter, -st::ZAxis, kGravity);
  st::Force::Custom(x.forces, new SpaceForces(&x));
  x.system.realizeTopology();
  st::State state = x.system.getDefaultState();
  // A liftable body starts settled in its resting contact (sunk by its own
  // weight), so that a hand closing on it does not hold up part of it.
  for (const auto& b : x.bodies)
    if (b.info.liftable) b.mobod.setQToFitTranslation(state, st::Vec3(0, 0, -kRestSinkM));
  if (integrator == Integrator::kRungeKuttaMerson) {
    x.integrator = std::make_unique<st::RungeKuttaMersonIntegrator>(x.system);
    x.integrator->setAccuracy(1e-4);
  } else {
    x.integrator = std::make_unique<st::SemiExplicitEulerIntegrator>(x.system, step_s);
  }
  x.integrator->initialize(state);
  for (const auto& b : x.bodies) x.infos.push_back(b.info);
}

VirtualSpace::~VirtualSpace() = default;

std::optional<std::string> VirtualSpace::Grasp(const Eigen::Vector3d& point,
                                               const Coupling& coupling) {
  Impl& x = *impl_;
  const st::State& s = x.integrator->getState();
  int best = -1;
  double best_top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < x.bodies.size(); ++i) {
    const SimBody& b = x.bodies[i];
    const st::Transform X_GB = b.mobod.getBodyTransform(s);
    const Eigen::Vector3d local = ToEigen(~X_GB * ToSimTK(point));
    if (local.z() < -1e-3) continue;  // its base is above the hand
    if (!PolygonContains(b.outline, local.head<2>())) continue;
    const double top = X_GB.p()[2] + b.height;
    if (top > best_top) best = static_cast<int>(i), best_top = top;
  }
  x.grasped = best;
  x.coupling = coupling;
  x.hand = point;
  x.hand_velocity.setZero();
  if (best < 0) return std::nullopt;
  const st::Transform X_GB = x.bodies[best].mobod.getBodyTransform(s);
  st::Vec3 station = ~X_GB * ToSimTK(point);
  station[2] = std::clamp(station[2], 0.0, x.bodies[best].height);
  x.grasp_station = station;
  return x.bodies[best].info.id;
}

void VirtualSpace::Release() { impl_->grasped = -1; }

Eigen::Vector3d VirtualSpace::Step(const Eigen::Vector3d& hand,
                                   const Eigen::Vector3d& hand_velocity) {
  Impl& x = *impl_;
  x.hand = hand;
  x.hand_velocity = hand_velocity;
  x.integrator->stepTo(x.integrator->getTime() + x.step);
  return x.coupling_force;
}

std::vector<BodyPose> VirtualSpace::Poses() const {
  const Impl& x = *impl_;
  const st::State& s = x.integrator->getState();
  std::vector<BodyPose> poses;
  for (const auto& b : x.bodies) {
    const st::Transform X_GB = b.mobod.getBodyTransform(s);
    const st::Vec3 c = X_GB * st::Vec3(0, 0, b.centroid_z);
    const st::Mat33 r = X_GB.R().asMat33();
    poses.push_back({b.info.id, c[0], c[1], c[2], std::atan2(r(1, 0), r(0, 0))});
  }
  return poses;
}

const std::vector<BodyInfo>& VirtualSpace::bodies() const { return impl_->infos; }
double VirtualSpace::time_s() const { return impl_->integrator->getTime(); }
double VirtualSpace::step_s() const { return impl_->step; }
const std::string& VirtualSpace::scene() const { return impl_->scene; }
std::int64_t VirtualSpace::version() const { return impl_->version; }

}  // namespace hv::sim
