// Dual numbers: derivatives of the elementary functions against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "fchps/framework/dual_eigen.hpp"
#include "fchps/framework/scalar.hpp"

namespace fchps {
namespace {

using D = Dual<2>;

D seeded(double v) {
  D x(v);
  x.d[0] = 1.0;  // d/dx
  return x;
}

TEST(Dual, ElementaryDerivatives) {
  const double v = 0.7;
  const D x = seeded(v);
  EXPECT_NEAR(exp(x).d[0], std::exp(v), 1e-15);
  EXPECT_NEAR(log(x).d[0], 1 / v, 1e-15);
  EXPECT_NEAR(sqrt(x).d[0], 0.5 / std::sqrt(v), 1e-15);
  EXPECT_NEAR(sin(x).d[0], std::cos(v), 1e-15);
  EXPECT_NEAR(cos(x).d[0], -std::sin(v), 1e-15);
  EXPECT_NEAR(tanh(x).d[0], 1 - std::tanh(v) * std::tanh(v), 1e-15);
  EXPECT_NEAR(sinh(x).d[0], std::cosh(v), 1e-15);
  EXPECT_NEAR(asinh(x).d[0], 1 / std::sqrt(1 + v * v), 1e-15);
  EXPECT_NEAR(pow(x, 1.4).d[0], 1.4 * std::pow(v, 0.4), 1e-15);
  EXPECT_NEAR(pow(2.0, x).d[0], std::log(2.0) * std::pow(2.0, v), 1e-15);
  EXPECT_NEAR(atan(x).d[0], 1 / (1 + v * v), 1e-15);
}

// pow with one library call (p v / a for the slope) and the integer power by
// squaring agree with the closed forms, also at a = 0 and for nested duals.
TEST(Dual, PowersAndIntegerPowers) {
  for (double a : {0.3, 0.98, 1.0, 2.5}) {
    for (double p : {0.5, 1.4, 3.0, 115.0}) {
      const D y = pow(seeded(a), p);
      EXPECT_NEAR(y.v, std::pow(a, p), 1e-15 * std::pow(a, p));
      EXPECT_NEAR(y.d[0], p * std::pow(a, p - 1), 1e-13 * p * std::pow(a, p - 1));
    }
    for (unsigned n : {0u, 1u, 2u, 7u, 115u}) {
      const D y = ipow(seeded(a), n);
      const double v = std::pow(a, n), slope = n == 0 ? 0.0 : n * std::pow(a, n - 1.0);
      EXPECT_NEAR(ipow(a, n), v, 1e-13 * v) << a << "^" << n;
      EXPECT_NEAR(y.v, v, 1e-13 * v);
      EXPECT_NEAR(y.d[0], slope, 1e-13 * slope + 1e-300);
    }
  }
  const D at_zero = pow(seeded(0.0), 2.0);  // the slope p a^(p-1) = 0, not 0 / 0
  EXPECT_EQ(at_zero.v, 0.0);
  EXPECT_EQ(at_zero.d[0], 0.0);
  // Second derivative of x^115 through nested duals: 115 * 114 x^113.
  using DD = Dual<1, Dual<1>>;
  DD x(Dual<1>(0.99));
  x.v.d[0] = 1.0;
  x.d[0] = Dual<1>(1.0);
  const DD y = ipow(x, 115);
  EXPECT_NEAR(y.d[0].d[0], 115.0 * 114.0 * std::pow(0.99, 113), 1e-12 * 115.0 * 114.0);
  EXPECT_EQ(ipow(Tracer(2.0), 3).v, 8.0);
}

TEST(Dual, ProductQuotientAndSecondLane) {
  D x = seeded(3.0), y(2.0);
  y.d[1] = 1.0;  // d/dy in lane 1
  const D f = x * x * y / (x + y);
  // f = x^2 y / (x + y): df/dx = (2xy(x+y) - x^2 y)/(x+y)^2, df/dy = (x^2(x+y) - x^2 y)/(x+y)^2
  EXPECT_NEAR(f.v, 18.0 / 5.0, 1e-15);
  EXPECT_NEAR(f.d[0], (2 * 3 * 2 * 5 - 9 * 2) / 25.0, 1e-14);
  EXPECT_NEAR(f.d[1], (9 * 5 - 9 * 2) / 25.0, 1e-14);
}

TEST(Tracer, UnionOfDependenciesAndSelect) {
  Tracer a(1.0), b(2.0), c(3.0);
  a.deps = {0};
  b.deps = {2};
  c.deps = {5};
  const Tracer f = exp(a) * b + 2.0;
  EXPECT_EQ(f.deps, (std::vector<int32_t>{0, 2}));
  const Tracer g = select(f.v > 0, a, c);  // both branches stay in the pattern
  EXPECT_EQ(g.deps, (std::vector<int32_t>{0, 5}));
  EXPECT_DOUBLE_EQ(g.v, 1.0);
}

}  // namespace
}  // namespace fchps

namespace fchps {
namespace {

TEST(Dual, NestedGivesMixedSecondDerivatives) {
  // f(x, p) = p exp(p x): df/dx = p^2 exp(p x), d2f/dx dp = (2 p + p^2 x) exp(p x).
  using Inner = Dual<1>;
  using Outer = Dual<1, Inner>;
  const double xv = 0.4, pv = 1.3;
  Inner p(pv);
  p.d[0] = 1.0;  // the parameter lane
  Outer x(xv);
  x.d[0] = Inner(1.0);  // the state lane
  const Outer f = p * exp(p * x);
  const double e = std::exp(pv * xv);
  EXPECT_NEAR(f.v.v, pv * e, 1e-15);
  EXPECT_NEAR(f.v.d[0], (1 + pv * xv) * e, 1e-14);        // df/dp
  EXPECT_NEAR(f.d[0].v, pv * pv * e, 1e-14);              // df/dx
  EXPECT_NEAR(f.d[0].d[0], (2 * pv + pv * pv * xv) * e, 1e-14);  // d2f/dx dp
  EXPECT_EQ(value_of(f), f.v.v);
}

TEST(Dual, MatrixExponentialLanesAreFrechetDerivatives) {
  // M = X + s1 E1 + s2 E2 in lanes 0 and 1, lane 2 left at zero: lane k must
  // equal d/ds_k exp(M) (central differences), lane 2 exactly zero.
  Eigen::Matrix3d X, E[2];
  X << -0.7, 0.4, 0.1, 0.2, -1.1, 0.5, 0.0, 0.3, -0.2;
  E[0] << 0.1, -0.3, 0.2, 0.5, 0.0, 0.1, -0.2, 0.4, 0.3;
  E[1] << 0.0, 0.2, 0.0, -0.4, 0.3, 0.0, 0.1, 0.0, -0.5;
  Eigen::Matrix<Dual<3>, 3, 3> M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      M(i, j) = Dual<3>(X(i, j));
      M(i, j).d[0] = E[0](i, j);
      M(i, j).d[1] = E[1](i, j);
    }
  const Eigen::Matrix<Dual<3>, 3, 3> expM = matrix_exp(M);
  // The value against a Taylor series (not the same call): sum of X^k / k! to k = 30.
  Eigen::Matrix3d taylor = Eigen::Matrix3d::Identity(), term = Eigen::Matrix3d::Identity();
  for (int k = 1; k <= 30; ++k) {
    term = term * X / k;
    taylor += term;
  }
  const double h = 1e-6;
  for (int lane = 0; lane < 2; ++lane) {
    const Eigen::Matrix3d fd =
        (Eigen::Matrix3d(X + h * E[lane]).exp() - Eigen::Matrix3d(X - h * E[lane]).exp()) / (2 * h);
    EXPECT_GT(fd.norm(), 0.1);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(expM(i, j).d[lane], fd(i, j), 1e-9) << "lane " << lane;
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(expM(i, j).v, taylor(i, j), 1e-14);
      EXPECT_EQ(expM(i, j).d[2], 0.0);
    }
}

}  // namespace
}  // namespace fchps
