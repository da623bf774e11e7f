// Dual numbers: derivatives of the elementary functions against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "framework/scalar.hpp"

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
