#include "solver/motion/rigid_fit.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Dense>

#include "solver/motion/angle_manifold.h"

namespace hv::motion {
namespace {

using R = Result<MotionFit>;

std::string CheckPairs(const Points2& before, const Points2& after, std::size_t needed) {
  if (before.size() != after.size()) return "before and after differ in number of marks";
  if (before.size() < needed)
    return "needs at least " + std::to_string(needed) + " marks, got " +
           std::to_string(before.size());
  for (std::size_t i = 0; i < before.size(); ++i)
    if (!before[i].allFinite() || !after[i].allFinite()) return "a mark position is not finite";
  return "";
}

// The mean of each point set.
void Means(const Points2& before, const Points2& after, Eigen::Vector2d* cb, Eigen::Vector2d* ca) {
  cb->setZero();
  ca->setZero();
  for (std::size_t i = 0; i < before.size(); ++i) {
    *cb += before[i];
    *ca += after[i];
  }
  *cb /= static_cast<double>(before.size());
  *ca /= static_cast<double>(after.size());
}

double Rms(const model::Motion2& m, const Points2& before, const Points2& after) {
  double s = 0;
  for (std::size_t i = 0; i < before.size(); ++i)
    s += (Apply(m, before[i]) - after[i]).squaredNorm();
  return std::sqrt(s / before.size());
}

// Residual of one correspondence in units of sigma.
struct MarkResidual {
  MarkResidual(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double sigma)
      : p_(p), q_(q), inv_sigma_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* theta, const T* t, T* r) const {
    const T c = cos(theta[0]), s = sin(theta[0]);
    r[0] = (c * p_.x() - s * p_.y() + t[0] - q_.x()) * inv_sigma_;
    r[1] = (s * p_.x() + c * p_.y() + t[1] - q_.y()) * inv_sigma_;
    return true;
  }
  Eigen::Vector2d p_, q_;
  double inv_sigma_;
};

}  // namespace

double WrapAngle(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a <= -M_PI ? a + 2 * M_PI : a;
}

Eigen::Vector2d Apply(const model::Motion2& m, const Eigen::Vector2d& p) {
  return Eigen::Rotation2Dd(m.theta) * p + m.t;
}

model::Motion2 Compose(const model::Motion2& a, const model::Motion2& b) {
  model::Motion2 out;
  out.theta = WrapAngle(a.theta + b.theta);
  out.t = Eigen::Rotation2Dd(a.theta) * b.t + a.t;
  return out;
}

model::Motion2 Inverse(const model::Motion2& m) {
  model::Motion2 out;
  out.theta = WrapAngle(-m.theta);
  out.t = -(Eigen::Rotation2Dd(-m.theta) * m.t);
  return out;
}

std::optional<Eigen::Vector2d> FixedPoint(const model::Motion2& m) {
  if (WrapAngle(m.theta) == 0) return std::nullopt;
  const Eigen::Matrix2d i_r = Eigen::Matrix2d::Identity() - Eigen::Rotation2Dd(m.theta).matrix();
  return Eigen::Vector2d(i_r.fullPivLu().solve(m.t));
}

Result<MotionFit> FitFormula1(const Points2& before, const Points2& after) {
  if (auto why = CheckPairs(before, after, 3); !why.empty()) return R::Fail("formula (1): " + why);
  const int n = static_cast<int>(before.size());
  Eigen::Matrix3Xd A(3, n), Ap(3, n);
  for (int i = 0; i < n; ++i) {
    A.col(i) << before[i], 1.0;
    Ap.col(i) << after[i], 1.0;
  }
  const Eigen::Matrix3d AAt = A * A.transpose();
  // A A^T is singular when the marks lie on one line (their scatter matrix
  // is): the affine fit is then undetermined.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : before) mean += p;
  mean /= n;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : before) scatter += (p - mean) * (p - mean).transpose();
  if (scatter.determinant() <= 1e-6 * scatter.trace() * scatter.trace())
    return R::Fail("formula (1): the marks lie on one line");
  const Eigen::Matrix3d Rt = Ap * A.transpose() * AAt.inverse();
  MotionFit f;
  // Nearest rotation to the 2x2 linear part (its polar factor's angle).
  f.motion.theta = std::atan2(Rt(1, 0) - Rt(0, 1), Rt(0, 0) + Rt(1, 1));
  // Translation that best fits the rotated marks (the affine t absorbs shear otherwise).
  Eigen::Vector2d cb, ca;
  Means(before, after, &cb, &ca);
  f.motion.t = ca - Eigen::Rotation2Dd(f.motion.theta) * cb;
  f.motion.rms_residual_m = Rms(f.motion, before, after);
  f.used = n;
  return R::Ok(f);
}

Result<MotionFit> FitClosedForm(const Points2& before, const Points2& after) {
  if (auto why = CheckPairs(before, after, 2); !why.empty()) return R::Fail("rigid fit: " + why);
  const int n = static_cast<int>(before.size());
  Eigen::Vector2d cb, ca;
  Means(before, after, &cb, &ca);
  double sxx = 0, sxy = 0, spread = 0;  // sum of dot and cross products of centred pairs
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = before[i] - cb, q = after[i] - ca;
    sxx += p.dot(q);
    sxy += p.x() * q.y() - p.y() * q.x();
    spread += p.squaredNorm();
  }
  if (spread < 1e-12) return R::Fail("rigid fit: the marks coincide");
  MotionFit f;
  f.motion.theta = std::atan2(sxy, sxx);
  f.motion.t = ca - Eigen::Rotation2Dd(f.motion.theta) * cb;
  f.motion.rms_residual_m = Rms(f.motion, before, after);
  f.used = n;
  return R::Ok(f);
}

bool RobustFitOptions::IsValid(std::string* why) const {
  auto bad = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(sigma_m > 0 && std::isfinite(sigma_m))) return bad("sigma_m must be finite and > 0");
  if (!(loss_scale > 0 && std::isfinite(loss_scale))) return bad("loss_scale must be > 0");
  if (!(outlier_sigmas > 0 && std::isfinite(outlier_sigmas)))
    return bad("outlier_sigmas must be > 0");
  return true;
}

namespace {

// The marks that most agree on one rigid motion: each pair's motion, scored
// by its squared misses, each capped at `within` (a mark beyond it costs the
// same however far off). They are `use`d, from that pair's `motion`, when the
// rest are a minority and no other set of marks fits nearly as well; all are
// otherwise (no `motion`).
struct Consensus {
  std::vector<bool> use;
  std::optional<model::Motion2> motion;
};

Consensus FindConsensus(const Points2& before, const Points2& after, double within) {
  const std::size_t n = before.size();
  Consensus out{std::vector<bool>(n, true), std::nullopt};
  if (n < 3) return out;
  struct Hypothesis {
    double cost;
    std::vector<bool> agree;
    model::Motion2 motion;
  };
  std::vector<Hypothesis> hyps;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const auto two = FitClosedForm({before[i], before[j]}, {after[i], after[j]});
      if (!two.ok()) continue;
      Hypothesis h{0, std::vector<bool>(n), two.value->motion};
      for (std::size_t k = 0; k < n; ++k) {
        const double r = (Apply(h.motion, before[k]) - after[k]).norm();
        h.agree[k] = r <= within;
        h.cost += std::min(r * r, within * within);
      }
      hyps.push_back(std::move(h));
    }
  }
  if (hyps.empty()) return out;
  std::sort(hyps.begin(), hyps.end(),
            [](const Hypothesis& a, const Hypothesis& b) { return a.cost < b.cost; });
  // Another set of marks that fits nearly as well leaves it in doubt which
  // are off: three marks, the one off across the line of another pair, keep
  // two pairs' distances. Nearly as well: a pair whose distance changed by d
  // costs d^2 / 2 more than one that kept it; within (within / 2)^2, which
  // for a bound of 6 sigmas is 3 of d's noise (sqrt(2) sigma).
  const double doubt = 0.25 * within * within;
  for (std::size_t k = 1; k < hyps.size() && hyps[k].cost <= hyps[0].cost + doubt; ++k)
    if (hyps[k].agree != hyps[0].agree) return out;
  const auto count =
      static_cast<std::size_t>(std::count(hyps[0].agree.begin(), hyps[0].agree.end(), true));
  if (count < 2 || 2 * count <= n || count == n) return out;
  out.use = hyps[0].agree;
  out.motion = hyps[0].motion;
  return out;
}

}  // namespace

Result<MotionFit> FitRobust(const Points2& before, const Points2& after,
                            const RobustFitOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) return R::Fail("robust fit: " + why);
  auto start = FitClosedForm(before, after);
  if (!start.ok()) return start;
  double theta = start.value->motion.theta;
  double t[2] = {start.value->motion.t.x(), start.value->motion.t.y()};
  const std::size_t n = before.size();
  // A bounded loss still lets a far outlier pull with a constant force, which
  // few marks cannot outweigh: one of a fixed carrier's three marks, half
  // hidden behind a taller child's side, 0.7 mm off, turned the carrier's fit
  // by 6.5 mrad (random-165), and the child on its rail seemed to turn on it.
  // So the marks that most agree on one motion are fitted alone.
  const double within = o.outlier_sigmas * o.sigma_m;
  const Consensus agree = FindConsensus(before, after, within);
  const std::vector<bool>& use = agree.use;
  if (agree.motion) {
    theta = agree.motion->theta;
    t[0] = agree.motion->t.x();
    t[1] = agree.motion->t.y();
  }
  ceres::Problem problem;
  for (std::size_t i = 0; i < n; ++i) {
    if (!use[i]) continue;
    ceres::LossFunction* loss =
        o.loss == RobustFitOptions::Loss::kHuber
            ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(o.loss_scale))
            : new ceres::CauchyLoss(o.loss_scale);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MarkResidual, 2, 1, 2>(
                                 new MarkResidual(before[i], after[i], o.sigma_m)),
                             loss, &theta, t);
  }
  problem.SetManifold(&theta, new AngleManifold);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 50;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable())
    return R::Fail("robust fit: Ceres found no usable solution: " + summary.message);

  MotionFit f;
  f.motion.theta = WrapAngle(theta);
  f.motion.t = {t[0], t[1]};
  f.motion.rms_residual_m = Rms(f.motion, before, after);
  for (std::size_t i = 0; i < n; ++i)
    f.used += (Apply(f.motion, before[i]) - after[i]).norm() <= within;

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;  // two marks leave a well-posed 3-parameter fit; guard anyway
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks = {
      {&theta, &theta}, {&theta, t}, {t, t}};
  if (cov.Compute(blocks, &problem)) {
    double tt = 0, tx[2] = {0, 0}, xx[4] = {0, 0, 0, 0};
    cov.GetCovarianceBlock(&theta, &theta, &tt);
    cov.GetCovarianceBlock(&theta, t, tx);
    cov.GetCovarianceBlock(t, t, xx);
    f.covariance << tt, tx[0], tx[1], tx[0], xx[0], xx[1], tx[1], xx[2], xx[3];
  }
  return R::Ok(f);
}

}  // namespace hv::motion
