// RC and RLC circuits built from components against their analytic
// solutions, at tight tolerances (relative error <= 1e-6).
#include <gtest/gtest.h>

#include <cmath>

#include "support.hpp"
#include "fchps/systems/circuits.hpp"

namespace fchps {
namespace {

using testing::tight;

TEST(Circuits, RCChargingIsExponential) {
  auto run = testing::simulate(build_rc_charge(), tight(5.0, 0.05), {"c.v", "r.p.i"});
  const auto v = run.column("c.v"), i = run.column("r.p.i");
  const auto& t = run.times();
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double v_ref = 10.0 * (1.0 - std::exp(-t[k]));  // tau = RC = 1 s
    const double i_ref = 10.0 / 1e3 * std::exp(-t[k]);
    EXPECT_LT(testing::relative_error(v[k], v_ref), 1e-6) << "t = " << t[k];
    EXPECT_LT(testing::relative_error(i[k], i_ref), 1e-6) << "t = " << t[k];
  }
  // Charge conservation: the current into the capacitor integrates to C v.
  double q = 0;
  for (std::size_t k = 1; k < t.size(); ++k) q += 0.5 * (i[k] + i[k - 1]) * (t[k] - t[k - 1]);
  EXPECT_NEAR(q, 1e-3 * v.back(), 1e-3 * 1e-3 * v.back());  // trapezoid rule error ~ dt^2
}

TEST(Circuits, SeriesRLCStepResponseIsUnderdamped) {
  auto run = testing::simulate(build_rlc_step(), tight(0.02, 5e-5), {"c.v", "l.i"});
  const auto v = run.column("c.v"), i = run.column("l.i");
  const auto& t = run.times();
  const double R = 1.0, L = 1e-3, C = 100e-6, V = 1.0, t_step = 1e-3;
  const double alpha = R / (2 * L), w0 = 1 / std::sqrt(L * C), wd = std::sqrt(w0 * w0 - alpha * alpha);
  double v_peak = 0, i_peak = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double s = t[k] - t_step;
    const double v_ref = s <= 0 ? 0.0 : V * (1 - std::exp(-alpha * s) * (std::cos(wd * s) + alpha / wd * std::sin(wd * s)));
    const double i_ref = s <= 0 ? 0.0 : V / (L * wd) * std::exp(-alpha * s) * std::sin(wd * s);
    v_peak = std::max(v_peak, std::abs(v_ref));
    i_peak = std::max(i_peak, std::abs(i_ref));
    // Relative to the response amplitude (the solution crosses zero).
    EXPECT_LT(std::abs(v[k] - v_ref), 1e-6 * 1.6) << "t = " << t[k];
    EXPECT_LT(std::abs(i[k] - i_ref), 1e-6 * 0.3) << "t = " << t[k];
  }
  EXPECT_GT(v_peak, 1.5);  // overshoot ~ 1 + exp(-zeta pi / sqrt(1 - zeta^2)) = 1.60
}

}  // namespace
}  // namespace fchps
