// Splitting a part whose top shows two levels (decompose/top_steps.h), on
// synthetic top-view returns: the step line is recovered for any direction
// and place, and a flat top, a child standing on the part, or a top that is
// two levels but not on either side of one line are left whole.
#include "solver/decompose/top_steps.h"

#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

namespace hv::decompose {
namespace {

constexpr double kVoxelM = 0.6 / 256;
constexpr double kPixelM = 0.0012;  // the top view's spacing on a top at ~1 m
const Eigen::Vector2d kWorkspace(0.6, 0.6);

// A rectangle (centre, axes u and v = u turned by 90 degrees, half sizes).
Polygon2 Rect(const Eigen::Vector2d& c, const Eigen::Vector2d& u, double hu, double hv) {
  const Eigen::Vector2d v(-u.y(), u.x());
  return {c - hu * u - hv * v, c + hu * u - hv * v, c + hu * u + hv * v, c - hu * u + hv * v};
}

Decomposition OnePart(const Polygon2& outline, double top_m) {
  Decomposition d;
  Part p;
  p.footprint = p.contact = p.top = outline;
  p.top_height = top_m;
  p.base_height = 0;
  d.parts.push_back(p);
  RelateParts(kWorkspace, 1.5 * kVoxelM, &d);
  return d;
}

// Returns on a grid over `outline`, at the height `z_at` gives, with noise.
std::vector<Eigen::Vector3d> Returns(const Polygon2& outline,
                                     const std::function<double(const Eigen::Vector2d&)>& z_at,
                                     double sigma, std::mt19937& rng) {
  std::normal_distribution<double> noise(0, sigma);
  std::vector<Eigen::Vector3d> out;
  for (double x = -0.3; x < 0.3; x += kPixelM)
    for (double y = -0.3; y < 0.3; y += kPixelM) {
      const Eigen::Vector2d p(x, y);
      if (PolygonContains(outline, p)) out.emplace_back(x, y, z_at(p) + noise(rng));
    }
  return out;
}

std::vector<TopStep> Split(const std::vector<Eigen::Vector3d>& returns, Decomposition* d) {
  return SplitFlushSteps(returns, kVoxelM, kWorkspace, 1.5 * kVoxelM, TopStepOptions{}, d);
}

TEST(TopStepTest, TwoLevelsSplitAlongTheirStepInAnyDirection) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), unit(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const double a = angle(rng);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    const Eigen::Vector2d c(0.2 * unit(rng) - 0.1, 0.2 * unit(rng) - 0.1);
    const double w_high = 0.02 + 0.03 * unit(rng), w_low = 0.02 + 0.03 * unit(rng);
    const double high = 0.02 + 0.04 * unit(rng), step = 0.0035 + 0.0015 * unit(rng);
    const double sigma = trial % 2 ? 0.0009 : 0.0003;  // 3x and 1x the sensor's noise
    // Both boxes 80 mm long; the high one on u's side of the line through c.
    const Polygon2 outline = Rect(c + 0.5 * (w_high - w_low) * u, u, 0.5 * (w_high + w_low), 0.04);
    auto z_at = [&](const Eigen::Vector2d& p) { return (p - c).dot(u) > 0 ? high : high - step; };
    Decomposition d = OnePart(outline, kVoxelM * std::ceil(high / kVoxelM));
    const auto steps = Split(Returns(outline, z_at, sigma, rng), &d);
    ASSERT_EQ(steps.size(), 1u) << "trial " << trial;
    ASSERT_EQ(d.parts.size(), 2u);
    const TopStep& s = steps[0];
    EXPECT_GT(s.normal.dot(u), std::cos(M_PI / 180)) << "trial " << trial;  // within 1 degree
    EXPECT_NEAR(s.offset, u.dot(c), kPixelM) << "trial " << trial;
    EXPECT_NEAR(s.high_m, high, 0.0005);
    EXPECT_NEAR(s.low_m, high - step, 0.0005);
    // Each half is its box: area within 5%, top at its level, and the two touch.
    const double area[2] = {std::abs(SignedArea(d.parts[0].footprint)),
                            std::abs(SignedArea(d.parts[1].footprint))};
    EXPECT_NEAR(area[0], w_high * 0.08, 0.05 * w_high * 0.08) << "trial " << trial;
    EXPECT_NEAR(area[1], w_low * 0.08, 0.05 * w_low * 0.08) << "trial " << trial;
    EXPECT_NEAR(d.parts[0].top_height, high, 0.0005);
    EXPECT_NEAR(d.parts[1].top_height, high - step, 0.0005);
    EXPECT_EQ(d.parts[0].parent, -1);
    EXPECT_EQ(d.parts[1].parent, -1);
    ASSERT_EQ(d.adjacent.size(), 1u);
    EXPECT_EQ(d.free_space.size(), 2u);
  }
}

// At 3x the sensor's noise (0.9 mm) a step just over the 3 mm least is found
// too: the levels are judged on median heights, whose spread is a fraction
// of the returns' own (random-146 at 3x: boxes 37.0 and 40.1 mm tall, flush,
// stayed one part).
// Steps of `step_min` to `step_min + step_span` in random directions under
// range noise `sigma`: each is found, along its line, at its two heights.
void ExpectSmallStepsFound(double step_min, double step_span, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), unit(0, 1);
  for (int trial = 0; trial < 10; ++trial) {
    const double a = angle(rng);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    const Eigen::Vector2d c(0.2 * unit(rng) - 0.1, 0.2 * unit(rng) - 0.1);
    const double high = 0.02 + 0.04 * unit(rng), step = step_min + step_span * unit(rng);
    const Polygon2 outline = Rect(c, u, 0.04, 0.03);
    auto z_at = [&](const Eigen::Vector2d& p) { return (p - c).dot(u) > 0 ? high : high - step; };
    Decomposition d = OnePart(outline, kVoxelM * std::ceil(high / kVoxelM));
    const auto steps = Split(Returns(outline, z_at, sigma, rng), &d);
    ASSERT_EQ(steps.size(), 1u) << "trial " << trial << ", step " << step * 1e3 << " mm";
    const TopStep& s = steps[0];
    EXPECT_GT(s.normal.dot(u), std::cos(M_PI / 180)) << "trial " << trial;
    // The line passes through the step where the boxes are, within a pixel.
    EXPECT_NEAR(s.normal.dot(c), s.offset, kPixelM) << "trial " << trial;
    EXPECT_NEAR(s.high_m, high, 0.0005) << "trial " << trial;
    EXPECT_NEAR(s.low_m, high - step, 0.0005) << "trial " << trial;
  }
}

TEST(TopStepTest, AThreeMillimetreStepIsFoundAtThreeTimesTheNoise) {
  ExpectSmallStepsFound(0.0031, 0.0004, 0.0009, 19);
}

// random-438: boxes 38.3 and 40.8 mm tall, flush, stayed one object.
TEST(TopStepTest, ATwoAndAHalfMillimetreStepIsFoundAtTheDefaultNoise) {
  ExpectSmallStepsFound(0.0022, 0.0006, 0.0003, 23);
}

TEST(TopStepTest, AFlatTopIsLeftWhole) {
  std::mt19937 rng(11);
  for (const double sigma : {0.0003, 0.0009, 0.0015}) {
    const Polygon2 outline = Rect({0.05, -0.02}, {1, 0}, 0.04, 0.03);
    Decomposition d = OnePart(outline, 0.0305);
    const auto steps =
        Split(Returns(
                  outline, [](const Eigen::Vector2d&) { return 0.0301; }, sigma, rng),
              &d);
    EXPECT_TRUE(steps.empty()) << "sigma " << sigma;
    EXPECT_EQ(d.parts.size(), 1u);
  }
}

// A slope is not two levels: a 6 mm rise across a top splits by height into
// two groups as wide as the gap between them, median heights or not.
TEST(TopStepTest, ASlopedTopIsLeftWhole) {
  std::mt19937 rng(13);
  const Polygon2 outline = Rect({0, 0}, {1, 0}, 0.04, 0.03);
  for (const double sigma : {0.0003, 0.0009}) {
    Decomposition d = OnePart(outline, 0.035);
    const auto steps = Split(
        Returns(
            outline, [](const Eigen::Vector2d& p) { return 0.032 + 0.075 * p.x(); }, sigma, rng),
        &d);
    EXPECT_TRUE(steps.empty()) << "sigma " << sigma;
  }
}

// Two levels that no straight line parts (a low ring round a raised middle,
// as a carrier's top round a child's side returns would be) stay one part.
TEST(TopStepTest, LevelsThatNoLinePartsAreLeftWhole) {
  std::mt19937 rng(17);
  const Polygon2 outline = Rect({0, 0}, {1, 0}, 0.04, 0.04);
  Decomposition d = OnePart(outline, 0.03);
  const auto steps =
      Split(Returns(
                outline, [](const Eigen::Vector2d& p) { return p.norm() < 0.02 ? 0.0300 : 0.0260; },
                0.0003, rng),
            &d);
  EXPECT_TRUE(steps.empty());
  EXPECT_EQ(d.parts.size(), 1u);
}

// A child on the part is 10 mm or more above its top: out of the window, so
// the carrier with its child is not two levels; and a child of a part that is
// split goes with the half it stands on.
TEST(TopStepTest, AChildIsNoLevelAndGoesWithTheHalfUnderIt) {
  std::mt19937 rng(19);
  const Polygon2 outline = Rect({0, 0}, {1, 0}, 0.05, 0.04);
  {
    Decomposition d = OnePart(outline, 0.03);
    const auto steps =
        Split(Returns(
                  outline, [](const Eigen::Vector2d& p) { return p.x() > 0.01 ? 0.0400 : 0.0300; },
                  0.0003, rng),
              &d);
    EXPECT_TRUE(steps.empty());
  }
  Decomposition d = OnePart(outline, 0.03);
  Part child;
  child.parent = 0;
  child.footprint = child.contact = child.top = Rect({-0.03, 0}, {1, 0}, 0.01, 0.01);
  child.base_height = 0.026;
  child.top_height = 0.05;
  d.parts.push_back(child);
  const auto steps =
      Split(Returns(
                outline, [](const Eigen::Vector2d& p) { return p.x() > 0.01 ? 0.0300 : 0.0260; },
                0.0003, rng),
            &d);
  ASSERT_EQ(steps.size(), 1u);
  ASSERT_EQ(d.parts.size(), 3u);
  EXPECT_EQ(d.parts[2].parent, 1);  // the lower half, at x < 0.01
  EXPECT_EQ(d.parts[1].parent, -1);
}

TEST(TopStepTest, BadOptionsAreRefusedByName) {
  TopStepOptions o;
  o.min_step_m = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("min_step_m"), std::string::npos);
  o = {};
  o.max_misplaced_share = 0.7;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_misplaced_share"), std::string::npos);
  o = {};
  o.median_radius_voxels = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("median_radius_voxels"), std::string::npos);
}

}  // namespace
}  // namespace hv::decompose
