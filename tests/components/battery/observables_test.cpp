// The P2D cell's observables (P2DCell::declare_observables) on a 2C
// discharge: power = v i, the extremes bracket every node, and the lithium
// inventories agree with an independent computation from the raw
// concentrations and stay constant to round-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "components/battery/cell_support.hpp"
#include "fchps/framework/recorder.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

TEST(P2DObservables, PowerExtremesAndConservedInventories) {
  auto model = build_cell_discharge(2.0, 0.9);
  Assembly a(*model);
  const auto& cell = battery_testing::cell_of(*model);
  Recorder rec(a, {"cell.v", "cell.i", "cell.theta_se_p[0]", "cell.theta_se_p[11]", "cell.c_e[0]", "cell.c_e[35]",
                   "cell.P", "cell.n_Li_*", "cell.theta_se_p_m*", "cell.c_e_m*"});
  Simulation sim(a, battery_testing::options(900.0, 30.0));
  sim.add_observer(&rec);
  // Independent inventories from the raw concentrations, at every output.
  struct Check : Observer {
    const Assembly& a;
    const battery::P2DCell& cell;
    std::vector<double> solid, electrolyte;
    Check(const Assembly& a, const battery::P2DCell& c) : a(a), cell(c) {}
    void output(double, const double* y, const double*) override {
      const std::vector<double> state(y, y + a.size());
      const auto inv = battery_testing::lithium(cell, battery_testing::Probe{a, state});
      solid.push_back(inv.solid_n + inv.solid_p);
      electrolyte.push_back(inv.electrolyte);
    }
  } check(a, cell);
  sim.add_observer(&check);
  sim.run();

  const auto v = rec.column("cell.v"), i = rec.column("cell.i"), P = rec.column("cell.P");
  const auto n_s = rec.column("cell.n_Li_solid"), n_e = rec.column("cell.n_Li_electrolyte");
  const auto se_min = rec.column("cell.theta_se_p_min"), se_max = rec.column("cell.theta_se_p_max");
  const auto se0 = rec.column("cell.theta_se_p[0]"), se11 = rec.column("cell.theta_se_p[11]");
  const auto ce_min = rec.column("cell.c_e_min"), ce_max = rec.column("cell.c_e_max");
  const auto ce0 = rec.column("cell.c_e[0]"), ce35 = rec.column("cell.c_e[35]");
  ASSERT_GT(v.size(), 20u);
  for (std::size_t k = 0; k < v.size(); ++k) {
    EXPECT_NEAR(P[k], v[k] * i[k], 1e-12 * std::abs(P[k]));
    EXPECT_NEAR(P[k], v[k] * 12.0, 0.01 * 12.0 * 4.0);  // 2C of 6 Ah = 12 A
    EXPECT_LE(se_min[k], std::min(se0[k], se11[k]));
    EXPECT_GE(se_max[k], std::max(se0[k], se11[k]));
    EXPECT_LE(ce_min[k], std::min(ce0[k], ce35[k]));
    EXPECT_GE(ce_max[k], std::max(ce0[k], ce35[k]));
    // Two routes to the same inventories (bulk stoichiometries vs raw shells).
    EXPECT_NEAR(n_s[k], check.solid[k], 1e-12 * check.solid[k]);
    EXPECT_NEAR(n_e[k], check.electrolyte[k], 1e-12 * check.electrolyte[k]);
    // Conserved: no side reactions.
    EXPECT_NEAR(n_s[k], n_s.front(), 1e-10 * n_s.front()) << "output " << k;
    EXPECT_NEAR(n_e[k], n_e.front(), 1e-10 * n_e.front()) << "output " << k;
  }
  // Under discharge the cathode surface fills (theta rises) and the electrolyte polarises.
  EXPECT_GT(se_max.back(), se_max.front());
  EXPECT_GT(ce_max.back() - ce_min.back(), 50.0);
}

}  // namespace
}  // namespace fchps
