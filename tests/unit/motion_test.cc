// Rigid planar motion from marks: formula (1), the closed form and the robust
// Ceres fit, as properties over random motions, noise and outliers.
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "solver/motion/rigid_fit.h"

namespace hv::motion {
namespace {

constexpr double kExactM = 1e-9;

struct Case {
  model::Motion2 truth;
  Points2 before, after;
};

// Four to eight marks spread over a 6 cm top, moved by a random rigid motion;
// with `spacing_m`, no two nearer than that (as the scene's marks are spread).
Case RandomCase(std::mt19937_64& rng, double noise_m, int marks = 4, double spacing_m = 0) {
  std::uniform_real_distribution<double> u(-0.03, 0.03), angle(-0.6, 0.6), shift(-0.05, 0.05),
      where(-0.25, 0.25);
  std::normal_distribution<double> n(0.0, noise_m);
  Case c;
  c.truth.theta = angle(rng);
  c.truth.t = {shift(rng), shift(rng)};
  const Eigen::Vector2d centre(where(rng), where(rng));
  while (static_cast<int>(c.before.size()) < marks) {
    const Eigen::Vector2d p = centre + Eigen::Vector2d(u(rng), u(rng));
    bool near = false;
    for (const auto& q : c.before) near = near || (p - q).norm() < spacing_m;
    if (near) continue;
    c.before.push_back(p + Eigen::Vector2d(n(rng), n(rng)));
    c.after.push_back(Apply(c.truth, p) + Eigen::Vector2d(n(rng), n(rng)));
  }
  return c;
}

TEST(MotionTest, ComposeAndInverseAreConsistent) {
  std::mt19937_64 rng(1);
  for (int k = 0; k < 100; ++k) {
    const Case a = RandomCase(rng, 0), b = RandomCase(rng, 0);
    const Eigen::Vector2d p(0.1, -0.2);
    EXPECT_LT((Apply(Compose(a.truth, b.truth), p) - Apply(a.truth, Apply(b.truth, p))).norm(),
              kExactM);
    EXPECT_LT((Apply(Compose(Inverse(a.truth), a.truth), p) - p).norm(), kExactM);
  }
}

TEST(MotionTest, AFixedPointIsLeftInPlace) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d c(u(rng), u(rng));
    model::Motion2 m;
    m.theta = u(rng) * 10 + (u(rng) > 0 ? 0.01 : -0.01);
    m.t = c - Eigen::Rotation2Dd(m.theta) * c;  // a turn about c
    const auto pin = FixedPoint(m);
    ASSERT_TRUE(pin);
    EXPECT_LT((*pin - c).norm(), 1e-9);
    EXPECT_LT((Apply(m, *pin) - *pin).norm(), 1e-9);
  }
  EXPECT_FALSE(FixedPoint(model::Motion2{}));
}

TEST(MotionTest, AllThreeFitsRecoverANoiselessMotionExactly) {
  std::mt19937_64 rng(2);
  for (int k = 0; k < 200; ++k) {
    const Case c = RandomCase(rng, 0.0);
    for (const auto& fit : {FitFormula1(c.before, c.after), FitClosedForm(c.before, c.after),
                            FitRobust(c.before, c.after)}) {
      ASSERT_TRUE(fit.ok()) << fit.error;
      EXPECT_NEAR(fit.value->motion.theta, c.truth.theta, 1e-7);
      EXPECT_LT((fit.value->motion.t - c.truth.t).norm(), 1e-7);
      EXPECT_LT(*fit.value->motion.rms_residual_m, 1e-7);
    }
  }
}

TEST(MotionTest, RobustFitIgnoresAMisplacedMarkWhereFormula1DoesNot) {
  std::mt19937_64 rng(3);
  int robust_better = 0;
  for (int k = 0; k < 100; ++k) {
    Case c = RandomCase(rng, 5e-5, 6);
    c.after[0] += Eigen::Vector2d(0.004, -0.003);  // half occluded by the finger: 5 mm off
    RobustFitOptions o;
    o.sigma_m = 7e-5;
    const auto robust = FitRobust(c.before, c.after, o);
    const auto paper = FitFormula1(c.before, c.after);
    ASSERT_TRUE(robust.ok() && paper.ok());
    // Error where the marks are (t alone is the motion of the far-away origin).
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const auto& p : c.before) centre += p / c.before.size();
    const Eigen::Vector2d want = Apply(c.truth, centre);
    const double e_robust = (Apply(robust.value->motion, centre) - want).norm();
    const double e_paper = (Apply(paper.value->motion, centre) - want).norm();
    EXPECT_LT(e_robust, 1.5e-4) << "the outlier pulled the robust fit";
    EXPECT_LT(std::abs(robust.value->motion.theta - c.truth.theta), 0.01);
    EXPECT_EQ(robust.value->used, 5) << "the misplaced mark counts as an outlier";
    robust_better += e_robust < e_paper;
  }
  EXPECT_GE(robust_better, 90);
}

TEST(MotionTest, AMarkHalfHiddenAmongFewDoesNotTurnTheRobustFit) {
  // Three or four marks 15 mm apart or more, one of them 0.7 mm off (half
  // hidden behind a taller neighbour's side: random-165's carrier). The fit
  // is the other marks' own and leaves that one out, unless the marks leave
  // it in doubt which one is off (three marks, the one off across the line of
  // another pair: then all count, as before).
  std::mt19937_64 rng(5);
  const double sigma = 3e-5;
  for (int marks : {3, 4}) {
    int own = 0;
    for (int k = 0; k < 100; ++k) {
      Case c = RandomCase(rng, sigma / 2, marks, 0.015);
      c.after[k % marks] += Eigen::Rotation2Dd(0.1 * k) * Eigen::Vector2d(0.0007, 0);
      RobustFitOptions o;
      o.sigma_m = sigma;
      const auto f = FitRobust(c.before, c.after, o);
      ASSERT_TRUE(f.ok()) << f.error;
      Points2 b, a;  // the marks that are right
      for (int i = 0; i < marks; ++i)
        if (i != k % marks) b.push_back(c.before[i]), a.push_back(c.after[i]);
      const auto rest = FitClosedForm(b, a);
      ASSERT_TRUE(rest.ok());
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (const auto& p : b) centre += p / b.size();
      const bool same =
          (Apply(f.value->motion, centre) - Apply(rest.value->motion, centre)).norm() <
              0.1 * sigma &&
          std::abs(f.value->motion.theta - rest.value->motion.theta) < 1e-5;
      own += same;
    }
    EXPECT_GE(own, marks == 3 ? 65 : 98) << marks << " marks";
  }
}

TEST(MotionTest, CovarianceMatchesTheScatterOfTheEstimates) {
  // The fit's claimed standard deviation of theta against the spread over trials.
  std::mt19937_64 rng(4);
  const double sigma = 1e-4;
  double claimed = 0, sum_sq = 0;
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    const Case c = RandomCase(rng, sigma / std::sqrt(2.0), 4);
    RobustFitOptions o;
    o.sigma_m = sigma;  // before and after each carry half the variance
    const auto f = FitRobust(c.before, c.after, o);
    ASSERT_TRUE(f.ok());
    claimed += std::sqrt(f.value->covariance(0, 0));
    sum_sq += std::pow(f.value->motion.theta - c.truth.theta, 2);
  }
  const double actual = std::sqrt(sum_sq / trials);
  claimed /= trials;
  EXPECT_GT(claimed, 0.0);
  EXPECT_NEAR(actual / claimed, 1.0, 0.25) << "claimed " << claimed << " actual " << actual;
}

TEST(MotionTest, DegenerateMarksGiveAReasonNotAMotion) {
  const Points2 line = {{0, 0}, {0.01, 0}, {0.02, 0}};
  EXPECT_NE(FitFormula1(line, line).error.find("one line"), std::string::npos);
  EXPECT_NE(FitClosedForm({{0, 0}}, {{0, 0}}).error.find("at least 2"), std::string::npos);
  EXPECT_NE(FitClosedForm({{0, 0}, {0, 0}}, {{0, 0}, {0, 0}}).error.find("coincide"),
            std::string::npos);
  EXPECT_FALSE(FitRobust({{0, 0}, {NAN, 0}}, {{0, 0}, {1, 0}}).ok());
  RobustFitOptions bad;
  bad.sigma_m = -1;
  EXPECT_NE(FitRobust(line, line, bad).error.find("sigma_m"), std::string::npos);
  EXPECT_FALSE(FitFormula1({{0, 0}, {1, 0}}, {{0, 0}}).ok());
}

}  // namespace
}  // namespace hv::motion
