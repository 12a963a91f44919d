#pragma once
// A planar angle for Ceres: one parameter kept in (-pi, pi] (private to the
// .cc files that use Ceres; it includes Ceres).

#include <cmath>

#include <ceres/manifold.h>

namespace hv::motion {

class AngleManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 1; }
  int TangentSize() const override { return 1; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    *x_plus_delta = Wrap(*x + *delta);
    return true;
  }
  bool PlusJacobian(const double*, double* jacobian) const override {
    *jacobian = 1.0;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    *y_minus_x = Wrap(*y - *x);
    return true;
  }
  bool MinusJacobian(const double*, double* jacobian) const override {
    *jacobian = 1.0;
    return true;
  }

 private:
  static double Wrap(double a) {
    a = std::remainder(a, 2 * M_PI);
    return a <= -M_PI ? a + 2 * M_PI : a;
  }
};

}  // namespace hv::motion
