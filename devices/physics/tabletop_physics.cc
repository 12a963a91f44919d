#include "devices/physics/tabletop_physics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Simbody.h>
#include <Eigen/Geometry>

#include "devices/physics/friction.h"
#include "devices/scene/markers.h"
#include "solver/core/check.h"

namespace hv::physics {

namespace {

namespace st = SimTK;  // never `using namespace SimTK` beside Eigen

std::string TouchedNothing(double within_m) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "push: the finger touched nothing within %.3f m", within_m);
  return buf;
}

// Contact and friction parameters. Penalty stiffnesses are chosen so that the
// force limit (19.6 N) is reached within about 1 mm of penetration, and the
// friction regularisation velocity is well below the push speed (20 mm/s) so
// that sliding friction is within 3% of Coulomb's mu N.
constexpr double kFingerStiffnessN_M = 2.0e4;
constexpr double kFingerDampingNs_M = 10.0;
constexpr double kFingerFriction = 0.6;
constexpr double kSideSampleSpacingM = 0.004;
constexpr double kSideStiffnessPerSampleN_M = 2.0e3;
constexpr double kSideDampingPerSampleNs_M = 4.0;
constexpr double kSideFriction = 0.3;
constexpr double kStopStiffnessN_M = 2.0e4;
constexpr double kStopDissipationS_M = 1.0;
constexpr double kReportIntervalS = 0.001;
constexpr double kSettleS = 0.25;
// Fixed-step semi-explicit Euler: the stiffest mode (friction regularisation,
// time constant v_reg / (mu g) ~ 0.8 ms at mu = 0.6) is stable below ~1.6 ms,
// and a fixed step makes the cost of a push predictable.
constexpr double kStepS = 0.001;
constexpr int kPatchGrid = 4;
constexpr double kApproachStepM = 0.0002;  // marching step of the free approach
constexpr double kApproachGapM = 0.001;    // simulation starts this far from contact

Eigen::Vector3d ToEigen(const st::Vec3& v) { return {v[0], v[1], v[2]}; }
st::Vec3 ToSimTK(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

st::Transform Planar2(double yaw, double x, double y, double z) {
  return st::Transform(st::Rotation(yaw, st::ZAxis), st::Vec3(x, y, z));
}

// Signed distance from a point (body frame, xy) to the footprint outline,
// negative inside, with the outward normal at the nearest outline point.
struct Proximity {
  double distance;
  Eigen::Vector2d normal;
};

Proximity ProximityToFootprint(const scene::Shape& shape, const Eigen::Vector2d& p) {
  if (shape.type == scene::Shape::Type::kCylinder) {
    const double r = p.norm();
    const Eigen::Vector2d n = r > 1e-12 ? Eigen::Vector2d(p / r) : Eigen::Vector2d(1, 0);
    return {r - shape.radius, n};
  }
  const Eigen::Vector2d h = 0.5 * shape.box_size.head<2>();
  const Eigen::Vector2d q = p.cwiseAbs() - h;
  const Eigen::Vector2d sign(p.x() >= 0 ? 1.0 : -1.0, p.y() >= 0 ? 1.0 : -1.0);
  if (q.x() > 0 || q.y() > 0) {
    const Eigen::Vector2d outside = q.cwiseMax(0.0);
    return {outside.norm(), outside.cwiseProduct(sign).normalized()};
  }
  // Inside: the nearest side.
  if (q.x() > q.y()) return {q.x(), Eigen::Vector2d(sign.x(), 0)};
  return {q.y(), Eigen::Vector2d(0, sign.y())};
}

struct Body {
  std::string id;
  scene::Shape shape;
  int parent = -1;  // object index; -1 is the floor (Ground)
  bool welded = false;
  double height = 0.0;
  double mu = 0.0;
  double mass = 0.0;
  double carried_weight_n = 0.0;  // its own and everything above it
  double bounding_radius = 0.0;
  std::vector<Eigen::Vector2d> patches;  // body frame, equal shares of the weight
  std::vector<Eigen::Vector2d> outline;  // body frame, every kSideSampleSpacingM
  std::vector<Eigen::Vector2d> marks;    // painted on the top, body frame
  st::MobilizedBody mobod;
};

// The finger: where it is at time t (moving at `speed` until `stop_s`).
struct Finger {
  bool active = false;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector2d direction{1, 0};
  double speed = 0.0;
  double stop_s = std::numeric_limits<double>::infinity();  // travel at which it halts
  double t0 = 0.0;
  double friction = kFingerFriction;

  double Travel(double t) const { return std::min(speed * std::max(0.0, t - t0), stop_s); }
  Eigen::Vector3d Position(double t) const {
    const Eigen::Vector2d xy = start.head<2>() + direction * Travel(t);
    return {xy.x(), xy.y(), start.z()};
  }
  Eigen::Vector2d Velocity(double t) const {
    return speed * std::max(0.0, t - t0) < stop_s ? Eigen::Vector2d(direction * speed)
                                                  : Eigen::Vector2d::Zero();
  }
};

}  // namespace

struct TabletopPhysics::Impl {
  st::MultibodySystem system;
  st::SimbodyMatterSubsystem matter{system};
  st::GeneralForceSubsystem forces{system};
  std::vector<Body> bodies;
  Eigen::Vector2d floor_size;
  Finger finger;
  st::State state;

  explicit Impl(const scene::Scene& s);

  const st::MobilizedBody& ParentMobod(const Body& b) const {
    return b.parent < 0 ? matter.getGround() : bodies[b.parent].mobod;
  }
  st::MobilizedBody& UpdParentMobod(const Body& b) {
    return b.parent < 0 ? matter.updGround() : bodies[b.parent].mobod;
  }
  // Pose and velocity of every body at one evaluation; index n is the floor.
  struct Kinematics {
    std::vector<Eigen::Isometry3d> x;
    std::vector<Eigen::Vector3d> w, v;  // angular velocity, velocity of the body origin (world)
    Eigen::Vector2d PointVelocity(int i, const Eigen::Vector3d& p) const {
      return (v[i] + w[i].cross(p - x[i].translation())).head<2>();
    }
  };
  // Resultant force and moment about each body's origin (world); index n is the floor.
  struct Wrenches {
    std::vector<Eigen::Vector3d> f, m;
    void Add(const Kinematics& k, int i, const Eigen::Vector3d& p, const Eigen::Vector2d& force) {
      const Eigen::Vector3d f3(force.x(), force.y(), 0.0);
      f[i] += f3;
      m[i] += (p - k.x[i].translation()).cross(f3);
    }
  };
  int ParentIndex(const Body& b) const {
    return b.parent < 0 ? static_cast<int>(bodies.size()) : b.parent;
  }
  Kinematics KinematicsOf(const st::State& s) const;
  Eigen::Isometry3d WorldTBody(const st::State& s, const Body& b) const {
    const st::Transform& x = b.mobod.getBodyTransform(s);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.linear()(r, c) = x.R()[r][c];
    t.translation() = ToEigen(x.p());
    return t;
  }

  // Force on the finger from every object it presses; adds what it applies to `wrenches`.
  Eigen::Vector2d FingerContact(const st::State& s, const Kinematics& k, Wrenches* wrenches) const;
  void CalcForces(const st::State& s, st::Vector_<st::SpatialVec>& body_forces) const;
};

namespace {

class TabletopForces : public st::Force::Custom::Implementation {
 public:
  explicit TabletopForces(const TabletopPhysics::Impl* impl) : impl_(impl) {}
  void calcForce(const st::State& s, st::Vector_<st::SpatialVec>& body_forces,
                 st::Vector_<st::Vec3>&, st::Vector&) const override {
    impl_->CalcForces(s, body_forces);
  }
  st::Real calcPotentialEnergy(const st::State&) const override { return 0; }

 private:
  const TabletopPhysics::Impl* impl_;
};

}  // namespace

TabletopPhysics::Impl::Impl(const scene::Scene& s) : floor_size(s.floor.size) {
  const std::size_t n = s.objects.size();
  bodies.resize(n);
  // Carried weight: each object's mass goes to itself and every carrier below.
  std::vector<double> carried(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (auto k = std::optional<std::size_t>(i); k; k = s.IndexOf(s.objects[*k].on)) {
      carried[*k] += s.objects[i].mass;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto& o = s.objects[i];
    Body& b = bodies[i];
    b.id = o.id;
    b.shape = o.shape;
    b.parent = o.on == scene::kFloorId ? -1 : static_cast<int>(*s.IndexOf(o.on));
    b.welded = o.constraint.type == ConstraintType::kFixed;
    b.height = o.shape.Height();
    b.mu = s.FrictionOf(i);
    b.mass = o.mass;
    b.marks = scene::MarkPositions(s, i);
    b.carried_weight_n = kGravity * carried[i];
    const bool disk = o.shape.type == scene::Shape::Type::kCylinder;
    const Eigen::Vector2d half = disk ? Eigen::Vector2d(o.shape.radius, o.shape.radius)
                                      : Eigen::Vector2d(0.5 * o.shape.box_size.head<2>());
    b.bounding_radius = disk ? o.shape.radius : half.norm();
    for (int gx = 0; gx < kPatchGrid; ++gx) {
      for (int gy = 0; gy < kPatchGrid; ++gy) {
        const Eigen::Vector2d p(half.x() * ((2.0 * gx + 1) / kPatchGrid - 1),
                                half.y() * ((2.0 * gy + 1) / kPatchGrid - 1));
        if (!disk || p.norm() <= o.shape.radius) b.patches.push_back(p);
      }
    }
    const Polygon2 outline = o.shape.FootprintAt({0, 0}, 0).Outline(
        static_cast<int>(2 * M_PI * b.bounding_radius / kSideSampleSpacingM) + 8);
    for (std::size_t k = 0; k < outline.size(); ++k) {
      const Eigen::Vector2d a = outline[k], c = outline[(k + 1) % outline.size()];
      const int steps =
          std::max(1, static_cast<int>(std::ceil((c - a).norm() / kSideSampleSpacingM)));
      for (int j = 0; j < steps; ++j)
        b.outline.push_back(a + (c - a) * (static_cast<double>(j) / steps));
    }
  }

  // Mobilisers, parents first (scene order may list a child before its carrier).
  std::vector<bool> built(n, false);
  for (std::size_t done = 0; done < n;) {
    for (std::size_t i = 0; i < n; ++i) {
      if (built[i] || (bodies[i].parent >= 0 && !built[bodies[i].parent])) continue;
      const auto& o = s.objects[i];
      Body& b = bodies[i];
      const double h = b.height;
      const st::Vec3 com(0, 0, h / 2);
      const st::UnitInertia unit =
          o.shape.type == scene::Shape::Type::kCylinder
              ? st::UnitInertia::cylinderAlongZ(o.shape.radius, h / 2)
              : st::UnitInertia::brick(o.shape.box_size[0] / 2, o.shape.box_size[1] / 2, h / 2);
      const st::Body::Rigid info(st::MassProperties(o.mass, com, unit.shiftFromCentroid(-com)));
      st::MobilizedBody& parent = UpdParentMobod(b);
      // Pose of the child relative to its parent's top-centre frame.
      double parent_x = 0, parent_y = 0, parent_yaw = 0, parent_top = 0;
      if (b.parent >= 0) {
        const auto& po = s.objects[b.parent];
        parent_x = po.pose.x;
        parent_y = po.pose.y;
        parent_yaw = po.pose.yaw;
        parent_top = bodies[b.parent].height;
      }
      // Its offset from the parent along the world's axes, and along the parent's.
      const Eigen::Vector2d off(o.pose.x - parent_x, o.pose.y - parent_y);
      const Eigen::Vector2d rel = Eigen::Rotation2Dd(-parent_yaw) * off;
      const double yaw_rel = o.pose.yaw - parent_yaw;
      const auto& k = o.constraint;
      switch (k.type) {
        case ConstraintType::kFree: {
          st::MobilizedBody::Planar planar(parent, st::Transform(st::Vec3(0, 0, parent_top)), info,
                                           st::Transform());
          planar.setDefaultQ(st::Vec3(yaw_rel, rel.x(), rel.y()));
          b.mobod = planar;
          break;
        }
        case ConstraintType::kBounded: {
          // Limits are offsets along the world's axes at the start (the scene
          // format), so the planar joint's frame on the carrier is turned back
          // by the carrier's yaw: its axes are the world's, and turn with the
          // carrier only once the carrier turns.
          st::MobilizedBody::Planar planar(parent, Planar2(-parent_yaw, 0, 0, parent_top), info,
                                           st::Transform());
          planar.setDefaultQ(st::Vec3(o.pose.yaw, off.x(), off.y()));
          st::Force::MobilityLinearStop(forces, planar, st::MobilizerQIndex(1), kStopStiffnessN_M,
                                        kStopDissipationS_M, off.x() + k.bounded_x.lo,
                                        off.x() + k.bounded_x.hi);
          st::Force::MobilityLinearStop(forces, planar, st::MobilizerQIndex(2), kStopStiffnessN_M,
                                        kStopDissipationS_M, off.y() + k.bounded_y.lo,
                                        off.y() + k.bounded_y.hi);
          b.mobod = planar;
          break;
        }
        case ConstraintType::kRail: {
          const double alpha = std::atan2(k.rail_direction.y(), k.rail_direction.x()) - parent_yaw;
          st::MobilizedBody::Slider slider(parent, Planar2(alpha, rel.x(), rel.y(), parent_top),
                                           info,
                                           st::Transform(st::Rotation(alpha - yaw_rel, st::ZAxis)));
          const double inf = std::numeric_limits<double>::infinity();
          const double lo = k.rail_limits ? k.rail_limits->lo : -inf,
                       hi = k.rail_limits ? k.rail_limits->hi : inf;
          st::Force::MobilityLinearStop(forces, slider, st::MobilizerQIndex(0), kStopStiffnessN_M,
                                        kStopDissipationS_M, lo, hi);
          b.mobod = slider;
          break;
        }
        case ConstraintType::kAxis: {
          const Eigen::Vector2d centre_w =
              k.axis_center.value_or(Eigen::Vector2d(o.pose.x, o.pose.y));
          const Eigen::Vector2d centre_p =
              Eigen::Rotation2Dd(-parent_yaw) * (centre_w - Eigen::Vector2d(parent_x, parent_y));
          const Eigen::Vector2d centre_c =
              Eigen::Rotation2Dd(-o.pose.yaw) * (centre_w - Eigen::Vector2d(o.pose.x, o.pose.y));
          b.mobod = st::MobilizedBody::Pin(
              parent, Planar2(yaw_rel, centre_p.x(), centre_p.y(), parent_top), info,
              st::Transform(st::Vec3(centre_c.x(), centre_c.y(), 0)));
          break;
        }
        case ConstraintType::kFixed:
        case ConstraintType::kUnknown:
          b.mobod = st::MobilizedBody::Weld(parent, Planar2(yaw_rel, rel.x(), rel.y(), parent_top),
                                            info, st::Transform());
          break;
      }
      built[i] = true;
      ++done;
    }
  }
  st::Force::Custom(forces, new TabletopForces(this));
  system.realizeTopology();
  state = system.getDefaultState();
  system.realize(state, st::Stage::Position);
}

TabletopPhysics::Impl::Kinematics TabletopPhysics::Impl::KinematicsOf(const st::State& s) const {
  const std::size_t n = bodies.size();
  Kinematics k;
  k.x.assign(n + 1, Eigen::Isometry3d::Identity());
  k.w.assign(n + 1, Eigen::Vector3d::Zero());
  k.v.assign(n + 1, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    k.x[i] = WorldTBody(s, bodies[i]);
    const st::SpatialVec& vel = bodies[i].mobod.getBodyVelocity(s);
    k.w[i] = ToEigen(vel[0]);
    k.v[i] = ToEigen(vel[1]);
  }
  return k;
}

Eigen::Vector2d TabletopPhysics::Impl::FingerContact(const st::State& s, const Kinematics& k,
                                                     Wrenches* wrenches) const {
  Eigen::Vector2d on_finger = Eigen::Vector2d::Zero();
  if (!finger.active) return on_finger;
  const double t = s.getTime();
  const Eigen::Vector3d f = finger.Position(t);
  const Eigen::Vector2d vf = finger.Velocity(t);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const Eigen::Isometry3d& x = k.x[i];
    const double base = x.translation().z();
    if (f.z() < base || f.z() > base + b.height) continue;
    const Proximity prox = ProximityToFootprint(b.shape, (x.inverse() * f).head<2>());
    const double depth = kFingerRadiusM - prox.distance;
    if (depth <= 0) continue;
    const Eigen::Vector2d n = x.linear().topLeftCorner<2, 2>() * prox.normal;  // outward, world
    const Eigen::Vector3d at(f.x() - n.x() * prox.distance, f.y() - n.y() * prox.distance, f.z());
    const Eigen::Vector2d v_rel =
        vf - k.PointVelocity(static_cast<int>(i), at);  // finger relative to the surface
    const double fn =
        std::max(0.0, kFingerStiffnessN_M * depth + kFingerDampingNs_M * v_rel.dot(-n));
    const Eigen::Vector2d vt = v_rel - v_rel.dot(n) * n;
    // The finger drags the surface along: friction on the object opposes -vt.
    const Eigen::Vector2d ft = -RegularisedFriction(finger.friction * fn, vt, b.mass, kStepS);
    const Eigen::Vector2d on_object = -n * fn + ft;
    on_finger -= on_object;
    if (wrenches) wrenches->Add(k, static_cast<int>(i), at, on_object);
  }
  return on_finger;
}

void TabletopPhysics::Impl::CalcForces(const st::State& s,
                                       st::Vector_<st::SpatialVec>& body_forces) const {
  const int n = static_cast<int>(bodies.size());
  const Kinematics k = KinematicsOf(s);
  Wrenches wr;
  wr.f.assign(n + 1, Eigen::Vector3d::Zero());
  wr.m.assign(n + 1, Eigen::Vector3d::Zero());

  // Friction with the carrier, patch by patch.
  for (int i = 0; i < n; ++i) {
    const Body& b = bodies[i];
    if (b.welded || b.mu <= 0) continue;
    const int parent = ParentIndex(b);
    const double share = b.mu * b.carried_weight_n / b.patches.size();
    for (const auto& patch : b.patches) {
      const Eigen::Vector3d p = k.x[i] * Eigen::Vector3d(patch.x(), patch.y(), 0.0);
      const Eigen::Vector2d v = k.PointVelocity(i, p) - k.PointVelocity(parent, p);
      const Eigen::Vector2d f =
          RegularisedFriction(share, v, b.carried_weight_n / kGravity / b.patches.size(), kStepS);
      wr.Add(k, i, p, f);
      wr.Add(k, parent, p, -f);
    }
  }

  // Side contact between objects on the same carrier.
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j || bodies[i].parent != bodies[j].parent || (bodies[i].welded && bodies[j].welded))
        continue;
      const Eigen::Vector2d ci = k.x[i].translation().head<2>(),
                            cj = k.x[j].translation().head<2>();
      if ((ci - cj).norm() > bodies[i].bounding_radius + bodies[j].bounding_radius) continue;
      const Eigen::Isometry3d j_T_world = k.x[j].inverse();
      // Samples on i's outline that have entered j.
      for (const auto& q : bodies[i].outline) {
        const Eigen::Vector3d p = k.x[i] * Eigen::Vector3d(q.x(), q.y(), 0.0);
        const Proximity prox = ProximityToFootprint(bodies[j].shape, (j_T_world * p).head<2>());
        if (prox.distance >= 0) continue;
        const Eigen::Vector2d nj = k.x[j].linear().topLeftCorner<2, 2>() * prox.normal;
        const Eigen::Vector2d v_rel = k.PointVelocity(i, p) - k.PointVelocity(j, p);
        const double fn = std::max(0.0, kSideStiffnessPerSampleN_M * -prox.distance +
                                            kSideDampingPerSampleNs_M * v_rel.dot(-nj));
        const Eigen::Vector2d vt = v_rel - v_rel.dot(nj) * nj;
        // Friction on j opposes j's motion relative to i, i.e. follows v_rel.
        const double lighter = bodies[i].welded   ? bodies[j].mass
                               : bodies[j].welded ? bodies[i].mass
                                                  : std::min(bodies[i].mass, bodies[j].mass);
        const Eigen::Vector2d ft = -RegularisedFriction(kSideFriction * fn, vt, lighter, kStepS);
        const Eigen::Vector2d on_j = -nj * fn + ft;
        wr.Add(k, j, p, on_j);
        wr.Add(k, i, p, -on_j);
      }
    }
  }
  FingerContact(s, k, &wr);

  // Simbody's body forces are (moment, force) at the body origin, in Ground.
  for (int i = 0; i < n; ++i) {
    body_forces[bodies[i].mobod.getMobilizedBodyIndex()] +=
        st::SpatialVec(ToSimTK(wr.m[i]), ToSimTK(wr.f[i]));
  }
}

TabletopPhysics::TabletopPhysics(const scene::Scene& scene)
    : impl_(std::make_unique<Impl>(scene)) {}
TabletopPhysics::~TabletopPhysics() = default;

void TabletopPhysics::set_faults(const PhysicsFaults& faults) {
  impl_->finger.friction = faults.slipping_finger ? 0.0 : kFingerFriction;
}

world::Snapshot TabletopPhysics::Snapshot() const {
  world::Snapshot w;
  w.floor_size = impl_->floor_size;
  impl_->system.realize(impl_->state, st::Stage::Position);
  for (const Body& b : impl_->bodies)
    w.solids.push_back({b.id, b.shape, impl_->WorldTBody(impl_->state, b), b.marks});
  return w;
}

devices::DeviceResult<PushOutcome> TabletopPhysics::Push(const PushCommand& c,
                                                         double frame_interval_s,
                                                         const FrameObserver& observer) {
  using Result = devices::DeviceResult<PushOutcome>;
  if (!c.start.allFinite()) return Result::Fail("push: the start point must be finite");
  if (!c.direction.allFinite() || c.direction.norm() < 1e-9)
    return Result::Fail("push: the direction must be a finite, non-zero vector");
  if (!(c.speed_m_s > 0) || !(c.max_force_n > 0) || !(c.travel_after_contact_m >= 0)) {
    return Result::Fail("push: speed and force limit must be > 0, travel >= 0");
  }
  Impl& m = *impl_;
  const world::Snapshot before = Snapshot();
  // Clearance between the finger and the nearest object at finger height.
  const Eigen::Vector2d dir = c.direction.normalized();
  auto clearance = [&](const Eigen::Vector3d& f) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < m.bodies.size(); ++i) {
      const Eigen::Isometry3d& x = before.solids[i].world_T_body;
      const double base = x.translation().z();
      if (f.z() < base || f.z() > base + m.bodies[i].height) continue;
      best = std::min(
          best, ProximityToFootprint(m.bodies[i].shape, (x.inverse() * f).head<2>()).distance -
                    kFingerRadiusM);
    }
    return best;
  };
  // (Which object is not said: a real arm's collision check knows no names,
  // and the message reaches the model's reasons.)
  if (clearance(c.start) <= 0) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "push: the start point (%.3f, %.3f, %.3f) lies inside or against an object; "
                  "start outside every object",
                  c.start.x(), c.start.y(), c.start.z());
    return Result::Fail(buf);
  }
  // Everything is at rest before a push, so the free approach needs no
  // simulation: march the finger to just short of the first contact.
  double approach = 0.0;
  while (approach < c.max_approach_m &&
         clearance(c.start + Eigen::Vector3d(dir.x(), dir.y(), 0) * (approach + kApproachStepM)) >
             kApproachGapM) {
    approach += kApproachStepM;
  }
  if (approach >= c.max_approach_m) {
    return Result::Fail(TouchedNothing(c.max_approach_m));
  }
  const Eigen::Vector3d near_start = c.start + Eigen::Vector3d(dir.x(), dir.y(), 0) * approach;

  PushOutcome out;
  out.approach_m = approach;
  const double t_skip = approach / c.speed_m_s;
  m.finger = Finger{true,
                    near_start,
                    dir,
                    c.speed_m_s,
                    std::numeric_limits<double>::infinity(),
                    m.state.getTime(),
                    m.finger.friction};
  st::SemiExplicitEulerIntegrator integ(m.system, kStepS);
  integ.initialize(m.state);
  const double t0 = m.state.getTime();
  double contact_travel = -1.0, settle_until = std::numeric_limits<double>::infinity(),
         next_frame = t0;
  for (double t = t0;;) {
    t += kReportIntervalS;
    integ.stepTo(t);
    const st::State& s = integ.getState();
    m.system.realize(s, st::Stage::Velocity);
    const double force = m.FingerContact(s, m.KinematicsOf(s), nullptr).norm();
    const double travel = m.finger.Travel(t);
    out.samples.push_back({t_skip + t - t0, m.finger.Position(t), force});
    out.peak_force_n = std::max(out.peak_force_n, force);
    if (observer && frame_interval_s > 0 && t >= next_frame) {
      m.state = s;
      observer(t_skip + t - t0, Snapshot(), m.finger.Position(t));
      next_frame += frame_interval_s;
    }
    if (settle_until < std::numeric_limits<double>::infinity()) {
      if (t >= settle_until) break;
      continue;
    }
    if (force > 0 && contact_travel < 0) {
      contact_travel = travel;
      out.touched = true;
    }
    const bool limit = force >= c.max_force_n;
    const bool done = contact_travel >= 0 && travel - contact_travel >= c.travel_after_contact_m;
    const bool missed = contact_travel < 0 && approach + travel >= c.max_approach_m;
    if (limit || done || missed) {
      out.blocked = limit && !done;
      m.finger.stop_s = travel;  // the finger halts where it is
      out.travel_after_contact_m = contact_travel >= 0 ? travel - contact_travel : 0.0;
      settle_until = t + kSettleS;
    }
  }
  m.state = integ.getState();
  // Retract the finger: it no longer touches anything.
  m.finger.active = false;
  out.simulated_s = m.state.getTime() - t0;
  out.duration_s = t_skip + out.simulated_s;
  const world::Snapshot after = Snapshot();
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    const Eigen::Isometry3d& a = before.solids[i].world_T_body;
    const Eigen::Isometry3d& b = after.solids[i].world_T_body;
    const double yaw_a = std::atan2(a.linear()(1, 0), a.linear()(0, 0));
    const double yaw_b = std::atan2(b.linear()(1, 0), b.linear()(0, 0));
    ObjectMotion mo;
    mo.id = m.bodies[i].id;
    mo.theta = std::remainder(yaw_b - yaw_a, 2 * M_PI);
    mo.t = b.translation().head<2>() - Eigen::Rotation2Dd(mo.theta) * a.translation().head<2>();
    out.motions.push_back(mo);
  }
  if (!out.touched) return Result::Fail(TouchedNothing(c.max_approach_m));
  return {std::move(out), ""};
}

}  // namespace hv::physics
