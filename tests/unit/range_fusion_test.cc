// Dropout estimation and the fusion of repeated captures (property tests on
// synthetic range images with known, seeded dropout).
#include <random>

#include <gtest/gtest.h>

#include "solver/observe/range_fusion.h"

namespace hv {
namespace {

RangeImage Plane(int w, int h, double dropout, unsigned seed) {
  RangeImage img;
  img.intrinsics.width = w;
  img.intrinsics.height = h;
  img.depth_m.assign(static_cast<std::size_t>(w) * h, 0.8f);
  std::mt19937 rng(seed);
  std::bernoulli_distribution drop(dropout);
  for (auto& d : img.depth_m)
    if (drop(rng)) d = 0.0f;
  return img;
}

TEST(RangeFusionTest, EstimatesRandomDropoutWithinTwoPercentAtEveryRate) {
  for (double p : {0.0, 0.02, 0.05, 0.1, 0.2, 0.3}) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      EXPECT_NEAR(observe::EstimateDropout(Plane(320, 240, p, seed)), p, 0.02)
          << "p " << p << " seed " << seed;
    }
  }
}

TEST(RangeFusionTest, ConnectedRegionsWithoutReturnAreNotDropout) {
  // The sky beyond the table and a shadow: large holes, no random dropout.
  RangeImage img = Plane(320, 240, 0.0, 1);
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u)
      if (u > 200 || (u > 50 && u < 90 && v > 100 && v < 140))
        img.depth_m[static_cast<std::size_t>(v) * 320 + u] = 0.0f;
  EXPECT_LT(observe::EstimateDropout(img), 0.001);
}

TEST(RangeFusionTest, FusingCapturesLeavesTheProductOfTheirDropouts) {
  RangeImage a = Plane(320, 240, 0.2, 1);
  const RangeImage b = Plane(320, 240, 0.2, 2), c = Plane(320, 240, 0.2, 3);
  EXPECT_GT(observe::FillMissingReturns(&a, b), 0);
  EXPECT_NEAR(1.0 - a.ReturnFraction(), 0.04, 0.01);
  observe::FillMissingReturns(&a, c);
  EXPECT_NEAR(1.0 - a.ReturnFraction(), 0.008, 0.004);
  // A pixel that returned keeps its own depth.
  RangeImage d = Plane(4, 1, 0.0, 1), e = Plane(4, 1, 0.0, 2);
  d.depth_m = {0.5f, 0.0f, 0.7f, 0.0f};
  e.depth_m = {0.9f, 0.6f, 0.0f, 0.0f};
  EXPECT_EQ(observe::FillMissingReturns(&d, e), 1);
  EXPECT_EQ(d.depth_m, (std::vector<float>{0.5f, 0.6f, 0.7f, 0.0f}));
}

}  // namespace
}  // namespace hv
