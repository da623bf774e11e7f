// Topologies composed without C++ (systems/models/*.toml), each checked on
// its physics: the fuel cell with an equivalent-circuit pack and the LQ
// split reading its SOC; three sources each behind its own converter; the
// paper's pack as 28 individually modelled cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fchps/components/battery/battery_args.hpp"
#include "support.hpp"

namespace fchps {
namespace {

TEST(Topologies, FuelCellWithAnEquivalentCircuitPackUnderTheLqSplit) {
  const auto r = testing::run_target("fc-ecm");
  EXPECT_DOUBLE_EQ(r->sim->time(), 500.0);
  EXPECT_LT(r->figure("bus_power_balance_max_rel_error"), 1e-6);
  EXPECT_LT(r->figure("energy_balance_rel_error"), 1e-3);
  for (int p = 0; p < 7; ++p) EXPECT_NEAR(r->figure("lambda_O2_plateau_end_" + std::to_string(p)), 2.0, 0.02) << p;
  // The split recharges the pack from 50 % towards its 80 % set-point.
  EXPECT_EQ(r->figure("soc_start"), 0.5);
  EXPECT_GT(r->figure("soc_final"), 0.65);
  EXPECT_LT(r->figure("soc_final"), 0.8);
  EXPECT_GE(r->figure("riccati_solves"), 7.0);
  EXPECT_EQ(r->figure("riccati_failures"), 0.0);
  // The pack is the equivalent circuit's: v = 28 (OCV(soc) - R0 i - v1).
  const auto v = r->column("battery.v"), cell_v = r->column("cell.v");
  for (std::size_t k = 0; k < v.size(); ++k) ASSERT_NEAR(v[k], 28.0 * cell_v[k], 1e-9 * v[k]);
}

TEST(Topologies, ThreeSourcesEachBehindItsOwnConverterSplitTheLoadByFrequency) {
  const auto r = testing::run_target("fc-battery-supercap");
  EXPECT_DOUBLE_EQ(r->sim->time(), 500.0);
  EXPECT_LT(r->figure("bus_power_balance_max_rel_error"), 1e-6);
  EXPECT_LT(r->figure("energy_balance_rel_error"), 1e-3);
  // The bank's converter holds the bus (within 10 % through the steps, on it at the plateau ends),
  // the battery's brings the bank back to 120 V.
  const auto& t = r->recorder->times();
  const auto v_bus = r->column("v_bus.v"), v_sc = r->column("v_sc.v");
  for (double v : v_bus) ASSERT_NEAR(v, 60.0, 6.0);
  for (std::size_t k = 0; k < t.size(); ++k)
    for (double end : {39.5, 79.5, 119.5, 159.5, 199.5, 249.5, 499.5})
      if (std::abs(t[k] - end) < 1e-9) {
        EXPECT_NEAR(v_bus[k], 60.0, 0.2) << "t = " << t[k];
        EXPECT_NEAR(v_sc[k], 120.0, 3.0) << "t = " << t[k];
      }
  // The fuel cell carries the mean (nearly all the energy), sees a smoothed load, and keeps lambda_O2.
  EXPECT_GT(r->figure("energy_fuel_cell_J"), 0.98 * r->figure("energy_load_J"));
  EXPECT_GT(r->figure("lambda_O2_min"), 1.85);
  EXPECT_LT(r->figure("lambda_O2_max"), 2.6);
  for (int p = 0; p < 7; ++p) EXPECT_NEAR(r->figure("lambda_O2_plateau_end_" + std::to_string(p)), 2.0, 0.02) << p;
}

// 28 cells in series carry one current, so each cell's SOC moves by the same
// charge over its own capacity: dSOC_k A_k is the same for every cell (the
// area is what spreads the capacity; D_s_n and R_f move only the voltage).
TEST(Topologies, TwentyEightIndividualCellsSpreadInSocByTheirCapacity) {
  const auto r = testing::run_target("paper-fchps-28-cells", {{"run.t_end_s", "60"}});
  EXPECT_GT(r->assembly->size(), 12000);
  battery::SeriesStringArgs a;
  a.cell = battery::CellPreset::PaperPackCell;
  a.count = 28;
  a.spread = 0.02;
  a.seed = 1;
  const auto cells = a.cells();
  std::vector<double> moved;
  for (int k = 0; k < 28; ++k) {
    const auto soc = r->column("battery.cell" + std::to_string(k) + ".soc");
    EXPECT_NEAR(soc.front(), 0.5, 1e-12);
    moved.push_back((soc.back() - soc.front()) * cells[k].area);
  }
  const auto [lo, hi] = std::minmax_element(moved.begin(), moved.end());
  EXPECT_GT(std::abs(*lo), 0.0);
  EXPECT_LT((*hi - *lo) / std::abs(*lo), 1e-6) << "dSOC * A from " << *lo << " to " << *hi;
  EXPECT_GT(r->figure("cell_soc_spread_final"), 1e-4);
  for (int p = 0; p < 2; ++p) EXPECT_NEAR(r->figure("lambda_O2_plateau_end_" + std::to_string(p)), 2.0, 0.02) << p;
}

}  // namespace
}  // namespace fchps
