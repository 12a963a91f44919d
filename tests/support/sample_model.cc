#include "tests/support/sample_model.h"

namespace hv::testing {

using namespace hv::model;  // NOLINT: fixture code that names many model types

namespace {

Node Object(const std::string& id, double x, double y, double z0, double h) {
  Node n;
  n.id = id;
  n.kind = NodeKind::kObject;
  n.centroid = {x, y, z0 + h / 2};
  n.bbox_min = {x - 0.03, y - 0.03, z0};
  n.bbox_max = {x + 0.03, y + 0.03, z0 + h};
  n.top_height = z0 + h;
  n.volume = 0.06 * 0.06 * h;
  n.footprint = Footprint::Rectangle({x, y}, 0.0, {0.03, 0.03}).Outline();
  n.markers = {{x + 0.01, y, z0 + h}, {x - 0.01, y, z0 + h}};
  return n;
}

Constraint Known(ConstraintType type, double confidence) {
  Constraint k;
  k.type = type;
  k.confidence = confidence;
  return k;
}

}  // namespace

model::Model RichModel() {
  Model m;
  m.scene = "desk";
  m.version = 4;
  m.complete = false;
  m.nodes = {Node::Floor(),
             Node::FreeSpace(),
             Object("o1", 0, 0, 0, 0.02),
             Object("o2", 0.1, 0, 0.02, 0.03),
             Object("o3", -0.1, 0, 0.02, 0.03),
             Object("o4", -0.04, 0, 0.02, 0.03),
             Object("o5", 0.0, 0.1, 0.02, 0.01),
             Object("o6", 0.0, -0.1, 0.02, 0.01)};
  m.nodes[3].mass = 0.3;
  m.nodes[3].friction = 0.4;

  Arc desk = Arc::Support("FL", "o1");
  desk.constraint = Known(ConstraintType::kFixed, 0.99);
  desk.contact_height = 0.0;
  desk.contact_polygon = m.nodes[2].footprint;
  desk.free_space = Polygon2{{-0.3, -0.3}, {0.3, -0.3}, {0.3, 0.3}, {-0.3, 0.3}};
  PushEvidence push;
  push.point = {0.03, 0.0, 0.01};
  push.direction = {-1.0, 0.0};
  push.distance = 0.02;
  push.peak_force_n = 19.6;
  push.motion.theta = 1e-4;
  push.motion.t = {-2e-5, 1e-5};
  push.motion.rms_residual_m = 1.5e-4;
  push.relative_motion = push.motion;
  desk.pushes = {push, push};

  Arc drawer = Arc::Support("o1", "o2");
  drawer.constraint = Known(ConstraintType::kRail, 0.9);
  drawer.constraint.direction = Eigen::Vector2d(1, 1).normalized();
  drawer.constraint.rail_limits = Interval{-0.02, 0.05};
  Arc cup = Arc::Support("o1", "o3");
  cup.constraint = Known(ConstraintType::kAxis, 0.8);
  cup.constraint.center = {-0.1, 0.0};
  Arc tray = Arc::Support("o1", "o4");
  tray.constraint = Known(ConstraintType::kBounded, 0.7);
  tray.constraint.limits_x = {-0.01, 0.012};
  tray.constraint.limits_y = {-0.005, 0.0};
  Arc book = Arc::Support("o1", "o5");
  book.constraint = Known(ConstraintType::kFree, 0.95);
  Arc unknown = Arc::Support("o1", "o6");
  unknown.constraint.reason = "marks occluded during both pushes";

  m.arcs = {desk, drawer, cup, tray, book, unknown, Arc::Adjacent("o3", "o4")};
  for (const char* leaf : {"o2", "o3", "o4", "o5", "o6"}) m.arcs.push_back(Arc::Free(leaf));
  return m;
}

}  // namespace hv::testing
