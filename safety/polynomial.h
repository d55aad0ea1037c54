#pragma once
// Polynomials in time and the degree-7 stop polynomial.
//
// The paper says "an 8th order polynomial" under 8 boundary conditions (position, velocity,
// acceleration and jerk at both ends). Eight conditions fix exactly eight coefficients, so
// we use degree 7 (8 coefficients), the unique interpolant; no extra optimality condition.

#include <array>

namespace skystop::safety {

/// p(t) = sum_{i=0}^{7} c[i] t^i: coefficients in INCREASING powers of t.
class Polynomial {
 public:
  static constexpr int kCoefficients = 8;
  using Coefficients = std::array<double, kCoefficients>;

  Polynomial() { c_.fill(0.0); }
  explicit Polynomial(const Coefficients& c) : c_(c) {}

  /// The `derivative`-th derivative (0 = value) at t, by Horner's rule.
  double Eval(double t, int derivative) const;
  /// The value at t (Horner's rule; inline: the hot path of the feasibility checks).
  double Eval(double t) const {
    double r = c_[kCoefficients - 1];
    for (int i = kCoefficients - 2; i >= 0; --i) r = r * t + c_[i];
    return r;
  }
  /// The derivative polynomial.
  Polynomial Derivative() const;
  const Coefficients& coefficients() const { return c_; }

  /// The unique degree-7 polynomial on [0, T] with p, p', p'', p''' = (x0, v0, a0, j0) at 0
  /// and (xf, 0, 0, 0) at T. T > 0.
  static Polynomial Stop(double x0, double v0, double a0, double j0, double xf, double T);

  /// The end position xf of a degree-7 stop on [0, T] that minimises the integrated squared
  /// acceleration, int_0^T p''(t)^2 dt (the free-end-position stop of the fallback).
  static double FreeStopEnd(double x0, double v0, double a0, double j0, double T);

 private:
  Coefficients c_;
};

}  // namespace skystop::safety
