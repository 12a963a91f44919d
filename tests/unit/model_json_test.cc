#include "solver/model/model_json.h"

#include <random>

#include <gtest/gtest.h>

#include "solver/core/format_error.h"

namespace hv::model {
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

// A model that uses every arc kind, every constraint class and the evidence.
Model RichModel() {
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

std::string ErrorOf(const Model& m) {
  try {
    ValidateModel(m, "model.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(ModelJsonTest, RichModelIsValidAndRoundTrips) {
  const Model m = RichModel();
  ASSERT_EQ(ErrorOf(m), "");
  const std::string text = ModelToJsonText(m);
  const Model back = ParseModel(text, "round-trip");
  EXPECT_EQ(back, m);
  EXPECT_EQ(ModelToJsonText(back), text);
  // The one-line form used by `model watch` reads back the same.
  EXPECT_EQ(ParseModel(ModelToJsonText(m, -1), "line"), m);
  EXPECT_EQ(ModelToJsonText(m, -1).find('\n'), std::string::npos);
}

TEST(ModelJsonTest, RoundTripKeepsEveryBitOfRandomNumbers) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    Model m = RichModel();
    for (auto& n : m.nodes) {
      if (n.kind != NodeKind::kObject) continue;
      n.centroid += Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1e-3;
      n.volume = std::abs(u(rng)) * 1e-3;
      for (auto& p : n.footprint) p += Eigen::Vector2d(u(rng), u(rng)) * 1e-7;
    }
    m.arcs[0].pushes[0].motion.theta = u(rng);
    EXPECT_EQ(ParseModel(ModelToJsonText(m), "random"), m);
  }
}

TEST(ModelJsonTest, UnknownConstraintHasNullDofAndBlocksComplete) {
  Model m = RichModel();
  const std::string text = ModelToJsonText(m);
  EXPECT_NE(text.find("\"dof_translation\": null"), std::string::npos);
  m.complete = true;
  EXPECT_EQ(ErrorOf(m),
            "model.json: /arcs/5/constraint/type: \"unknown\" is not allowed in a model with "
            "\"complete\": true");
  m.arcs[5].constraint = Known(ConstraintType::kFree, 0.9);
  EXPECT_EQ(ErrorOf(m), "");
  EXPECT_TRUE(m.AllSupportSettled());
}

TEST(ModelJsonTest, ConsumersIgnoreFieldsTheyDoNotKnow) {
  std::string text = ModelToJsonText(RichModel());
  text.replace(text.find("\"complete\""), 10, "\"added_in_v2\": {\"x\": 1}, \"complete\"");
  std::vector<std::string> warnings;
  EXPECT_EQ(ParseModel(text, "model.json", &warnings), RichModel());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "model.json: /added_in_v2: unknown field, ignored");
}

TEST(ModelJsonTest, LookupsFindNodesAndSupportArcs) {
  const Model m = RichModel();
  ASSERT_NE(m.FindNode("o3"), nullptr);
  EXPECT_EQ(m.FindNode("nope"), nullptr);
  ASSERT_NE(m.SupportOf("o2"), nullptr);
  EXPECT_EQ(m.SupportOf("o2")->parent, "o1");
  EXPECT_EQ(m.SupportOf("FL"), nullptr);
  EXPECT_FALSE(m.AllSupportSettled());
}

TEST(ModelJsonTest, ValidationCoversModelsBuiltInCode) {
  Model m = RichModel();
  m.arcs[1].parent = "o2";  // drawer on itself
  EXPECT_EQ(ErrorOf(m), "model.json: /arcs/1/parent: an object cannot support itself");
  m = RichModel();
  m.arcs[1].constraint.direction = {0.5, 0.5};
  EXPECT_EQ(ErrorOf(m), "model.json: /arcs/1/constraint/direction: must have unit length");
  m = RichModel();
  m.arcs.push_back(Arc::Adjacent("o4", "o3"));  // the same pair in the other order
  EXPECT_EQ(ErrorOf(m), "model.json: /arcs/12: duplicate adjacent arc \"o4\" - \"o3\"");
}

}  // namespace
}  // namespace hv::model
