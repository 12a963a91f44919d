#pragma once
// Rigid planar motion from mark correspondences (the paper's section 5.3).
//
// Two estimators side by side:
//  - FitFormula1: the paper's formula (1), [R t] = A' A^T (A A^T)^-1, an
//    affine least-squares fit of homogeneous points; its linear part is then
//    projected onto the nearest rotation (the affine fit itself is not rigid).
//  - FitRobust: a rigid least-squares fit with Ceres (theta on an angle
//    manifold, a Huber or Cauchy loss scaled by the measurement noise) and its
//    covariance, started from the closed-form rigid fit (FitClosedForm).
// Ceres stays inside the .cc.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/result.h"
#include "solver/model/model.h"

namespace hv::motion {

using Points2 = std::vector<Eigen::Vector2d>;

/// p' = R(theta) p + t.
Eigen::Vector2d Apply(const model::Motion2& m, const Eigen::Vector2d& p);
/// First `b`, then `a`.
model::Motion2 Compose(const model::Motion2& a, const model::Motion2& b);
model::Motion2 Inverse(const model::Motion2& m);
/// The point a turn leaves in place, (I - R) c = t; nullopt for no turn.
std::optional<Eigen::Vector2d> FixedPoint(const model::Motion2& m);
/// Wraps an angle into (-pi, pi].
double WrapAngle(double a);

struct MotionFit {
  model::Motion2 motion;  ///< with rms_residual_m set
  /// Covariance of (theta [rad], tx [m], ty [m]); zero when unknown.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  int used = 0;  ///< correspondences that carried weight (all, or inliers for robust)
};

/// The paper's formula (1). Needs three marks not on one line.
Result<MotionFit> FitFormula1(const Points2& before, const Points2& after);

/// Closed-form rigid least squares (centroids and the cross-covariance angle).
/// Needs two distinct marks.
Result<MotionFit> FitClosedForm(const Points2& before, const Points2& after);

struct RobustFitOptions {
  enum class Loss { kHuber, kCauchy };
  Loss loss = Loss::kHuber;
  double sigma_m = 1e-4;        ///< noise of one residual component
  double loss_scale = 3.0;      ///< the loss bends at this many sigmas
  double outlier_sigmas = 6.0;  ///< residuals beyond this do not count as used
  bool IsValid(std::string* why) const;
};

/// Robust rigid fit with its covariance (scaled by sigma^2). Needs two distinct marks.
/// With three marks or more, those that most agree on one motion (each pair's,
/// within `outlier_sigmas`) are fitted alone when the rest are a minority and
/// no other set fits nearly as well; otherwise all are, under the loss.
Result<MotionFit> FitRobust(const Points2& before, const Points2& after,
                            const RobustFitOptions& options = {});

}  // namespace hv::motion
