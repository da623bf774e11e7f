// The gain-scheduled LQR block on a scalar plant x' = a x + b u with the
// scheduling signal s: re-solves only when s moves by more than 1 %, the
// gain equals the scalar CARE's closed form, limits hold, failures keep the
// previous gain.
#include <gtest/gtest.h>

#include <cmath>

#include "fchps/components/control/lqr_block.hpp"
#include "fchps/components/control/profiles.hpp"
#include "support.hpp"

namespace fchps::control {
namespace {

// x' = s0 x + s1 u, equilibrium x = 1 held by u = -s0 / s1.
struct ScalarModel {
  static constexpr int nx = 1, nu = 1, ns = 2;
  template <class T> void f(const T* x, const T* u, const double* s, T* dxdt) const { dxdt[0] = s[0] * x[0] + s[1] * u[0]; }
  void equilibrium(const double* s, double* x_bar, double* u_bar) const {
    x_bar[0] = 1.0;
    u_bar[0] = s[1] != 0.0 ? -s[0] / s[1] : 0.0;
  }
};

// The plant as a component: x' = a x + b u with a, b, u as inputs.
class ScalarPlant : public Atomic<ScalarPlant> {
 public:
  ScalarPlant(std::string name, double x0) : Atomic(std::move(name)), x0_(x0) {}
  std::string type_name() const override { return "test.ScalarPlant"; }
  RealInput a{*this, "a"}, b{*this, "b"}, u{*this, "u"};
  RealOutput x{*this, "x"};
  template <class T> void equations(Local<T>& e) const { e[dynamics] = e.der(x.y) - (e(a.u) * e(x.y) + e(b.u) * e(u.u)); }
  void start(double* v, double*) const override { v[x.y.index] = x0_; }

 private:
  double x0_;
  Eq dynamics = equation("dynamics");
};

double discrete_of(const testing::Run& run, const AtomicComponent& c, Discrete d) {
  for (const auto& L : run.assembly->leaves())
    if (L.component == &c) return run.assembly->discrete()[L.discrete0 + d.index];
  return NAN;
}

struct Loop {
  testing::Run run;
  LQRBlock<ScalarModel>* lqr;
};

Loop closed_loop(std::vector<double> times, std::vector<double> a, std::vector<double> b, double x0, double t_end) {
  auto m = std::make_unique<Composite>("m");
  auto& sa = m->add<PiecewiseConstant>("sa", times, a);
  auto& sb = m->add<PiecewiseConstant>("sb", times, b);
  auto& plant = m->add<ScalarPlant>("plant", x0);
  Eigen::MatrixXd Q(1, 1), R(1, 1);
  Q << 2.0;
  R << 1.0;
  auto& lqr = m->add<LQRBlock<ScalarModel>>("lqr", ScalarModel{}, Q, R, 0.1, std::vector<double>{-5.0},
                                             std::vector<double>{5.0});
  m->connect(sa.y, plant.a);
  m->connect(sb.y, plant.b);
  m->connect(sa.y, lqr.s(0));
  m->connect(sb.y, lqr.s(1));
  m->connect(plant.x, lqr.x(0));
  m->connect(lqr.u(0), plant.u);
  SolverOptions o;
  o.t_end = t_end;
  o.output_interval = 0.1;
  o.rtol = 1e-9;
  o.atol = 1e-10;
  return {testing::simulate(std::move(m), o, {"plant.x", "lqr.u0"}), &lqr};
}

// Scalar CARE 2 a p - b^2 p^2 / r + q = 0: K = b p / r = (a + sqrt(a^2 + b^2 q / r)) / b.
double scalar_gain(double a, double b, double q, double r) { return (a + std::sqrt(a * a + b * b * q / r)) / b; }

TEST(LQRBlock, SchedulesOnOnePercentAndMatchesTheScalarCare) {
  auto loop = closed_loop({0.0, 1.0, 2.0}, {1.0, 1.005, 1.2}, {1.0, 1.0, 1.0}, -2.0, 10.0);
  const auto& run = loop.run;
  // a moved by 0.5 % at t = 1 (no re-solve), by 19 % at t = 2 (re-solve).
  EXPECT_EQ(discrete_of(run, *loop.lqr, loop.lqr->solves()), 2.0);
  const auto x = run.column("plant.x"), u = run.column("lqr.u0");
  // Starting far away the law saturates at u_max = 5.
  EXPECT_DOUBLE_EQ(u.front(), 5.0);
  for (double v : u) EXPECT_LE(v, 5.0 + 1e-12);
  // Settled at the equilibrium x = 1 with the final gain.
  EXPECT_NEAR(x.back(), 1.0, 1e-6);
  Eigen::MatrixXd A(1, 1), B(1, 1);
  const double s[2] = {1.2, 1.0}, xb = 1.0, ub = -1.2;
  loop.lqr->linearize(&xb, &ub, s, A, B);
  EXPECT_DOUBLE_EQ(A(0, 0), 1.2);
  EXPECT_DOUBLE_EQ(B(0, 0), 1.0);
  // K is stored as discrete state K0 (index after u_bar0 and x_bar0).
  const double K = discrete_of(run, *loop.lqr, Discrete{2});
  EXPECT_NEAR(K, scalar_gain(1.2, 1.0, 2.0, 1.0), 1e-10);
}

TEST(LQRBlock, KeepsItsGainWhenTheCareFailsAndStopsWithoutOne) {
  // a = 1 (unstable) and b = 0 from t = 1: (A, B) not stabilizable; the block keeps the gain of b = 1.
  auto loop = closed_loop({0.0, 1.0}, {1.0, 1.0}, {1.0, 0.0}, 1.0, 2.0);
  EXPECT_EQ(discrete_of(loop.run, *loop.lqr, loop.lqr->failed_solves()), 1.0);
  EXPECT_NE(loop.lqr->last_failure().find("stabiliz"), std::string::npos) << loop.lqr->last_failure();
  EXPECT_NEAR(discrete_of(loop.run, *loop.lqr, Discrete{2}), scalar_gain(1.0, 1.0, 2.0, 1.0), 1e-10);
  // With b = 0 from the start there is no gain to keep: the run stops, naming the block.
  try {
    closed_loop({0.0}, {1.0}, {0.0}, 1.0, 1.0);
    FAIL();
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("LQR 'lqr': no gain"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fchps::control
