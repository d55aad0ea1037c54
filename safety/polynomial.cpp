#include "safety/polynomial.h"

#include <Eigen/Dense>

namespace skystop::safety {
namespace {

// In normalised time s = t / T with b_i = c_i T^i, the end conditions on b_4..b_7 are
// M b = rhs, rows: value, first, second and third derivative at s = 1:
//   M = [1 1 1 1; 4 5 6 7; 12 20 30 42; 24 60 120 210]. Its exact inverse:
const Eigen::Matrix4d& EndInverse() {
  static const Eigen::Matrix4d inv = [] {
    Eigen::Matrix4d m;
    m << 35, -15, 2.5, -1.0 / 6.0,  //
        -84, 39, -7, 0.5,           //
        70, -34, 6.5, -0.5,         //
        -20, 10, -2, 1.0 / 6.0;     //
    return m;
  }();
  return inv;
}

// Normalised coefficients b_0..b_7 of the stop through xf.
Polynomial::Coefficients Normalised(double x0, double v0, double a0, double j0, double xf,
                                    double T) {
  Polynomial::Coefficients b;
  b[0] = x0;
  b[1] = v0 * T;
  b[2] = 0.5 * a0 * T * T;
  b[3] = j0 * T * T * T / 6.0;
  const Eigen::Vector4d rhs(xf - (b[0] + b[1] + b[2] + b[3]),
                            -(b[1] + 2.0 * b[2] + 3.0 * b[3]),
                            -(2.0 * b[2] + 6.0 * b[3]),
                            -(6.0 * b[3]));
  const Eigen::Vector4d hi = EndInverse() * rhs;
  for (int i = 0; i < 4; ++i) b[4 + i] = hi[i];
  return b;
}

}  // namespace

double Polynomial::Eval(double t, int derivative) const {
  // kFalling[d][i] = i (i-1) ... (i-d+1): the factor of c_i t^(i-d) in the d-th derivative.
  static constexpr double kFalling[4][kCoefficients] = {
      {1, 1, 1, 1, 1, 1, 1, 1},
      {0, 1, 2, 3, 4, 5, 6, 7},
      {0, 0, 2, 6, 12, 20, 30, 42},
      {0, 0, 0, 6, 24, 60, 120, 210}};
  if (derivative >= kCoefficients) return 0.0;
  double result = 0.0;
  if (derivative < 4) {
    const double* f = kFalling[derivative];
    for (int i = kCoefficients - 1; i >= derivative; --i) result = result * t + f[i] * c_[i];
    return result;
  }
  for (int i = kCoefficients - 1; i >= derivative; --i) {
    double f = 1.0;
    for (int m = 0; m < derivative; ++m) f *= static_cast<double>(i - m);
    result = result * t + f * c_[i];
  }
  return result;
}

Polynomial Polynomial::Derivative() const {
  Coefficients d;
  d.fill(0.0);
  for (int i = 1; i < kCoefficients; ++i) d[i - 1] = static_cast<double>(i) * c_[i];
  return Polynomial(d);
}

Polynomial Polynomial::Stop(double x0, double v0, double a0, double j0, double xf,
                            double T) {
  Coefficients c = Normalised(x0, v0, a0, j0, xf, T);
  double scale = 1.0;
  for (int i = 0; i < kCoefficients; ++i) {
    c[i] /= scale;  // c_i = b_i / T^i
    scale *= T;
  }
  return Polynomial(c);
}

double Polynomial::FreeStopEnd(double x0, double v0, double a0, double j0, double T) {
  // b(xf) = b(0) + xf * (b(1) - b(0)) is affine in xf; so is p''(s). Minimise
  // int_0^1 (A(s) + xf B(s))^2 ds  =>  xf = -<A, B> / <B, B>, with <P, Q> = int_0^1 P Q ds
  // evaluated exactly from the coefficients. (The 1/T^3 scale of the true integral does
  // not move the minimiser.)
  const Coefficients b0 = Normalised(x0, v0, a0, j0, 0.0, T);
  const Coefficients b1 = Normalised(x0, v0, a0, j0, 1.0, T);
  std::array<double, kCoefficients> A{}, B{};  // second-derivative coefficients, power i-2
  for (int i = 2; i < kCoefficients; ++i) {
    A[i - 2] = i * (i - 1) * b0[i];
    B[i - 2] = i * (i - 1) * (b1[i] - b0[i]);
  }
  double ab = 0.0, bb = 0.0;
  for (int i = 0; i < kCoefficients - 2; ++i) {
    for (int j = 0; j < kCoefficients - 2; ++j) {
      ab += A[i] * B[j] / (i + j + 1);
      bb += B[i] * B[j] / (i + j + 1);
    }
  }
  return -ab / bb;
}

}  // namespace skystop::safety
