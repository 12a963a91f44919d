#include "solver/model/model_json.h"

#include <random>

#include <gtest/gtest.h>

#include "solver/core/format_error.h"
#include "tests/support/sample_model.h"

namespace hv::model {
namespace {

using hv::testing::RichModel;

Constraint Known(ConstraintType type, double confidence) {
  Constraint k;
  k.type = type;
  k.confidence = confidence;
  return k;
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
