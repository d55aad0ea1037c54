// Degree-7 stop polynomials: boundary conditions as a property over many random states.
#include "safety/polynomial.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace skystop::safety {
namespace {

TEST(Polynomial, CoefficientsAreIncreasingPowers) {
  Polynomial::Coefficients c{};
  c[0] = 1.0;
  c[1] = 2.0;
  c[3] = -1.0;  // 1 + 2t - t^3
  const Polynomial p(c);
  EXPECT_DOUBLE_EQ(p.Eval(2.0), 1 + 4 - 8);
  EXPECT_DOUBLE_EQ(p.Eval(2.0, 1), 2 - 3 * 4);
  EXPECT_DOUBLE_EQ(p.Eval(2.0, 2), -6 * 2);
  EXPECT_DOUBLE_EQ(p.Eval(2.0, 3), -6);
  EXPECT_DOUBLE_EQ(p.Eval(2.0, 4), 0);
  EXPECT_DOUBLE_EQ(p.Derivative().Eval(2.0), p.Eval(2.0, 1));
}

// Stop-sized states (world positions, a stop of a few metres): every condition to 1e-9.
TEST(Polynomial, StopMeetsAllEightBoundaryConditions) {
  std::mt19937_64 g(20240611);
  std::uniform_real_distribution<double> x(-50, 50), dx(-3, 3), v(-5, 5), a(-10, 10),
      j(-50, 50), T(0.2, 5.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double x0 = x(g), v0 = v(g), a0 = a(g), j0 = j(g), xf = x0 + dx(g), tf = T(g);
    const Polynomial p = Polynomial::Stop(x0, v0, a0, j0, xf, tf);
    ASSERT_NEAR(p.Eval(0, 0), x0, 1e-9);
    ASSERT_NEAR(p.Eval(0, 1), v0, 1e-9);
    ASSERT_NEAR(p.Eval(0, 2), a0, 1e-9);
    ASSERT_NEAR(p.Eval(0, 3), j0, 1e-9);
    ASSERT_NEAR(p.Eval(tf, 0), xf, 1e-9) << "trial " << trial;
    ASSERT_NEAR(p.Eval(tf, 1), 0.0, 1e-9) << "trial " << trial;
    ASSERT_NEAR(p.Eval(tf, 2), 0.0, 1e-9) << "trial " << trial;
    ASSERT_NEAR(p.Eval(tf, 3), 0.0, 1e-9) << "trial " << trial;
  }
}

// Any state: the end conditions hold to 1e-10 of the derivative's natural scale
// (S / T^k with S = |xf - x0| + |v0| T + |a0| T^2 + |j0| T^3).
TEST(Polynomial, StopEndConditionsHoldRelativeToScale) {
  std::mt19937_64 g(99);
  std::uniform_real_distribution<double> x(-100, 100), v(-20, 20), a(-50, 50), j(-500, 500),
      T(0.05, 20.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double x0 = x(g), v0 = v(g), a0 = a(g), j0 = j(g), xf = x(g), tf = T(g);
    const Polynomial p = Polynomial::Stop(x0, v0, a0, j0, xf, tf);
    const double S = std::abs(xf - x0) + std::abs(v0) * tf + std::abs(a0) * tf * tf +
                     std::abs(j0) * tf * tf * tf + std::abs(x0);
    ASSERT_NEAR(p.Eval(tf, 0), xf, 1e-10 * S);
    for (int k = 1; k <= 3; ++k)
      ASSERT_NEAR(p.Eval(tf, k), 0.0, 1e-10 * S / std::pow(tf, k)) << trial << " k " << k;
  }
}

// int_0^T p''(t)^2 dt by Simpson's rule.
double AccelEnergy(const Polynomial& p, double T) {
  const int n = 2000;
  double s = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    const double a = p.Eval(T * i / n, 2);
    s += w * a * a;
  }
  return s * T / (3 * n);
}

TEST(Polynomial, FreeStopEndMinimisesAccelerationEnergy) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> v(-5, 5), a(-10, 10), j(-50, 50), T(0.3, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double v0 = v(g), a0 = a(g), j0 = j(g), tf = T(g);
    const double xf = Polynomial::FreeStopEnd(1.0, v0, a0, j0, tf);
    const double e = AccelEnergy(Polynomial::Stop(1.0, v0, a0, j0, xf, tf), tf);
    for (double d : {-0.01, 0.01}) {
      EXPECT_LT(e, AccelEnergy(Polynomial::Stop(1.0, v0, a0, j0, xf + d, tf), tf));
    }
  }
  // At rest the free end is where it stands.
  EXPECT_NEAR(Polynomial::FreeStopEnd(3.0, 0, 0, 0, 1.0), 3.0, 1e-12);
  // Moving forward, it stops ahead.
  EXPECT_GT(Polynomial::FreeStopEnd(0.0, 2.0, 0, 0, 1.0), 0.0);
}

}  // namespace
}  // namespace skystop::safety
