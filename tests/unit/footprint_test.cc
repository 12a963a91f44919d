// Property tests for planar footprints: separation is symmetric, invariant
// under rigid motions, exact against interval arithmetic for axis-aligned
// rectangles and against dense boundary sampling for turned ones.
#include "solver/core/footprint.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace hv {
namespace {

constexpr int kSamples = 2000;
constexpr double kExactTolM = 1e-12;  // pure floating-point round-off
constexpr double kSampleSpacingM = 2e-4;
constexpr double kSamplingTolM = 2e-4;  // at most half a spacing, plus chord error

Footprint RandomFootprint(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-0.2, 0.2), size(0.005, 0.1), angle(-M_PI, M_PI);
  if (rng() % 3 == 0) return Footprint::Disk({pos(rng), pos(rng)}, size(rng));
  return Footprint::Rectangle({pos(rng), pos(rng)}, angle(rng), {size(rng), size(rng)});
}

Footprint Moved(const Footprint& f, double yaw, const Eigen::Vector2d& t) {
  Footprint g = f;
  const Eigen::Rotation2Dd r(yaw);
  g.center = r * f.center + t;
  g.yaw = f.yaw + yaw;
  return g;
}

TEST(FootprintTest, SeparationIsSymmetric) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < kSamples; ++i) {
    const Footprint a = RandomFootprint(rng), b = RandomFootprint(rng);
    EXPECT_NEAR(SignedSeparation(a, b), SignedSeparation(b, a), kExactTolM);
  }
}

TEST(FootprintTest, SeparationIsInvariantUnderRigidMotion) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), shift(-1.0, 1.0);
  for (int i = 0; i < kSamples; ++i) {
    const Footprint a = RandomFootprint(rng), b = RandomFootprint(rng);
    const double yaw = angle(rng);
    const Eigen::Vector2d t(shift(rng), shift(rng));
    EXPECT_NEAR(SignedSeparation(a, b), SignedSeparation(Moved(a, yaw, t), Moved(b, yaw, t)), 1e-9);
  }
}

TEST(FootprintTest, AxisAlignedRectanglesMatchIntervalArithmetic) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(-0.1, 0.1), half(0.01, 0.05);
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector2d ca(pos(rng), pos(rng)), cb(pos(rng), pos(rng));
    const Eigen::Vector2d ha(half(rng), half(rng)), hb(half(rng), half(rng));
    const Eigen::Vector2d gap = (ca - cb).cwiseAbs() - ha - hb;  // per axis
    // Apart on both axes: corner to corner; else the largest per-axis value
    // (a gap, or the smallest penetration when both overlap).
    const double expected = (gap.x() > 0 && gap.y() > 0) ? gap.norm() : gap.maxCoeff();
    // A rectangle turned by a quarter turn with swapped extents is the same set.
    const Footprint a = Footprint::Rectangle(ca, 0.0, ha);
    const Footprint b = Footprint::Rectangle(cb, M_PI / 2, {hb.y(), hb.x()});
    EXPECT_NEAR(SignedSeparation(a, b), expected, 1e-12);
  }
}

TEST(FootprintTest, SeparatedGapMatchesSampledBoundaryDistance) {
  std::mt19937_64 rng(4);
  int checked = 0;
  for (int i = 0; i < 150; ++i) {
    const Footprint a = RandomFootprint(rng), b = RandomFootprint(rng);
    const double sep = SignedSeparation(a, b);
    if (sep <= 0.0) continue;
    const Polygon2 pa = a.Outline(360), pb = b.Outline(360);
    // Dense samples along both outlines.
    auto densify = [](const Polygon2& p) {
      Polygon2 out;
      for (std::size_t k = 0; k < p.size(); ++k) {
        const auto& u = p[k];
        const auto& v = p[(k + 1) % p.size()];
        const int n = std::max(1, static_cast<int>((v - u).norm() / kSampleSpacingM));
        for (int s = 0; s < n; ++s) out.push_back(u + (v - u) * (double(s) / n));
      }
      return out;
    };
    // Distance from dense samples of one outline to the other outline's edges.
    double best = INFINITY;
    for (const auto& p : densify(pa)) {
      for (std::size_t k = 0; k < pb.size(); ++k) {
        const Eigen::Vector2d u = pb[k], v = pb[(k + 1) % pb.size()];
        const double t = std::clamp((p - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
        best = std::min(best, (u + t * (v - u) - p).norm());
      }
    }
    EXPECT_NEAR(sep, best, kSamplingTolM);
    ++checked;
  }
  EXPECT_GT(checked, 25);
}

TEST(FootprintTest, DistanceToOutlineIsTheRectanglesUnsignedDistance) {
  // Inside or out, the distance to a turned rectangle's outline is |q| past
  // the corner or the nearer face's, in the rectangle's own frame.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-0.2, 0.2), size(0.005, 0.1), angle(-M_PI, M_PI);
  for (int i = 0; i < kSamples; ++i) {
    const Footprint r =
        Footprint::Rectangle({pos(rng), pos(rng)}, angle(rng), {size(rng), size(rng)});
    const Eigen::Vector2d p(pos(rng), pos(rng));
    const Eigen::Vector2d q =
        (Eigen::Rotation2Dd(-r.yaw) * (p - r.center)).cwiseAbs() - r.half_extents;
    const double expected = q.maxCoeff() > 0 ? q.cwiseMax(0.0).norm() : -q.maxCoeff();
    EXPECT_NEAR(DistanceToOutline(r.Outline(), p), expected, kExactTolM);
  }
  EXPECT_EQ(DistanceToOutline({}, {0, 0}), INFINITY);
  // A degenerate edge (a repeated vertex) is its point.
  EXPECT_NEAR(DistanceToOutline({{0, 0}, {0, 0}}, {0.003, 0.004}), 0.005, kExactTolM);
}

TEST(FootprintTest, GridPointsInsideSampleTheAreaEvenly) {
  // A square fills its bounding box: every cell centre; a right triangle
  // (its lower-left half) keeps the cells below the diagonal, none on it.
  const Polygon2 square = Footprint::Rectangle({0, 0}, 0, {0.02, 0.02}).Outline();
  EXPECT_EQ(GridPointsInside(square, 4).size(), 16u);
  const Polygon2 triangle = {{0, 0}, {0.04, 0}, {0, 0.04}};
  const Polygon2 half = GridPointsInside(triangle, 4);
  EXPECT_EQ(half.size(), 6u);  // 3 + 2 + 1 cells wholly below the diagonal
  for (const auto& p : half) EXPECT_LT(p.x() + p.y(), 0.04);
  EXPECT_TRUE(GridPointsInside({}, 4).empty());
  EXPECT_TRUE(GridPointsInside(square, 0).empty());
}

TEST(FootprintTest, MeanDistanceFromCentroidMatchesTheClosedForms) {
  // A square of side L: L (sqrt 2 + asinh 1) / 6; a disk of radius R: 2 R / 3.
  constexpr double kL = 0.06, kR = 0.04, kGridTol = 0.01;  // relative
  const double square = kL * (std::sqrt(2.0) + std::asinh(1.0)) / 6;
  EXPECT_NEAR(MeanDistanceFromCentroid(Footprint::Rectangle({0, 0}, 0, {kL / 2, kL / 2}).Outline()),
              square, kGridTol * square);
  EXPECT_NEAR(MeanDistanceFromCentroid(Footprint::Disk({0.1, -0.2}, kR).Outline(128)), 2 * kR / 3,
              kGridTol * 2 * kR / 3);
  // It moves with the body and scales with it.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-0.2, 0.2), size(0.005, 0.1), angle(-M_PI, M_PI);
  for (int i = 0; i < 50; ++i) {
    const Footprint r = Footprint::Rectangle({0, 0}, 0, {size(rng), size(rng)});
    const double at_rest = MeanDistanceFromCentroid(r.Outline());
    EXPECT_NEAR(MeanDistanceFromCentroid(Moved(r, angle(rng), {pos(rng), pos(rng)}).Outline()),
                at_rest, kGridTol * at_rest);
    Footprint twice = r;
    twice.half_extents *= 2;
    EXPECT_NEAR(MeanDistanceFromCentroid(twice.Outline()), 2 * at_rest, kGridTol * at_rest);
  }
  EXPECT_EQ(MeanDistanceFromCentroid({}), 0.0);
  EXPECT_EQ(MeanDistanceFromCentroid({{0, 0}, {0.01, 0}, {0.02, 0}}), 0.0);  // no area
}

TEST(FootprintTest, FaceToFaceBlocksTouch) {
  // The two-blocks scene: 60 mm cubes centred at x = -0.03 and x = 0.03.
  const Footprint left = Footprint::Rectangle({-0.03, 0.0}, 0.0, {0.03, 0.03});
  const Footprint right = Footprint::Rectangle({0.03, 0.0}, 0.0, {0.03, 0.03});
  EXPECT_NEAR(SignedSeparation(left, right), 0.0, kExactTolM);
}

TEST(FootprintTest, ContainsAgreesWithOutline) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(-0.3, 0.3);
  for (int i = 0; i < 200; ++i) {
    const Footprint f = RandomFootprint(rng);
    if (f.kind != Footprint::Kind::kRectangle) continue;
    const Polygon2 outline = f.Outline();
    EXPECT_NEAR(SignedArea(outline), f.Area(), 1e-12);  // counter-clockwise
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector2d p(pos(rng), pos(rng));
      EXPECT_EQ(f.Contains(p), PolygonContains(outline, p)) << p.transpose();
    }
  }
}

TEST(FootprintTest, RejectsDegenerateShapes) {
  EXPECT_THROW(Footprint::Disk({0, 0}, 0.0), std::invalid_argument);
  EXPECT_THROW(Footprint::Rectangle({0, 0}, 0.0, {0.1, -0.1}), std::invalid_argument);
}

}  // namespace
}  // namespace hv
