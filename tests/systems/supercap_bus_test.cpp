// The composability check: supercapacitor -> DC/DC converter -> bus with a
// constant-power load, the duty cycle set by a PI on the bus voltage.
#include <gtest/gtest.h>

#include <cmath>

#include "support.hpp"
#include "fchps/systems/circuits.hpp"

namespace fchps {
namespace {

TEST(SupercapBus, HoldsTheBusAndConservesEnergy) {
  SolverOptions o = testing::prepare("supercap-bus").build.options;
  o.rtol = 1e-10;
  o.atol = 1e-10;
  auto run = testing::simulate(build_supercap_bus(), o,
                               {"supercap.v", "bus.v", "damper_c.v", "converter.I_conv", "load_energy.y",
                                "esr_loss_energy.y", "damper_loss_energy.y", "pi.u"});
  auto last = [&](const char* name) { return run.column(name).back(); };
  auto first = [&](const char* name) { return run.column(name).front(); };
  // The PI holds the bus at 100 V: within 2 % through the load steps, settled before the next one.
  const auto v_bus = run.column("bus.v");
  for (double v : v_bus) EXPECT_NEAR(v, 100.0, 2.0);
  for (std::size_t k = 0; k < v_bus.size(); ++k) {
    const double t = run.times()[k];
    if (std::abs(t - 1.99) < 1e-9 || std::abs(t - 5.99) < 1e-9 || std::abs(t - 10.0) < 1e-9) {
      EXPECT_NEAR(v_bus[k], 100.0, 0.01) << "t = " << t;
    }
  }
  // Demand: 2 kW for 2 s, 5 kW for 4 s, 1 kW for 4 s.
  EXPECT_NEAR(last("load_energy.y"), 2000 * 2 + 5000 * 4 + 1000 * 4, 1e-4);
  const double C_sc = 20.0, C_bus = 4.7e-3, C_d = 20e-3, L = 1e-3;
  auto stored = [&](auto pick) {
    return 0.5 * C_bus * std::pow(pick("bus.v"), 2) + 0.5 * C_d * std::pow(pick("damper_c.v"), 2) +
           0.5 * L * std::pow(pick("converter.I_conv"), 2);
  };
  const double from_source = 0.5 * C_sc * (std::pow(first("supercap.v"), 2) - std::pow(last("supercap.v"), 2));
  const double losses = last("esr_loss_energy.y") + last("damper_loss_energy.y");
  const double delta_stored = stored(last) - stored(first);
  const double balance = from_source - (last("load_energy.y") + losses + delta_stored);
  EXPECT_LT(std::abs(balance) / from_source, 1e-6) << "source " << from_source << " J, imbalance " << balance << " J";
  EXPECT_GT(losses, 0.0);
  // Steady state: the converter's duty is the voltage ratio, D = v_bus / v_supercap (lossless, no ESR drop aside).
  const double i_sc = 1000.0 / last("supercap.v");  // ~ input power / voltage at the end (1 kW)
  EXPECT_NEAR(last("pi.u"), 100.0 / (last("supercap.v") - 0.01 * i_sc), 2e-3);
}

}  // namespace
}  // namespace fchps
