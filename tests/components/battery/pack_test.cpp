// Battery packs (components/battery/pack.hpp) and the OCV table
// (components/battery/ocv_table.hpp): the table against the P2D cell's own
// open-circuit voltage and lithium bookkeeping, the N_s x N_p scaling of one
// cell against a single-cell run, K individually modelled cells in series
// against the scaled pack, and the paper's pack numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fchps/components/battery/ocv_table.hpp"
#include "fchps/components/battery/pack.hpp"
#include "fchps/components/battery/smith_cell.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "components/battery/cell_support.hpp"
#include "support.hpp"
#include "fchps/systems/battery_systems.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

using battery::OcvOptions;
using battery::OcvPath;

using battery_testing::options;

const battery::P2DMesh kCoarse{4, 3, 4, 5};  // 45 differential states: fast, same physics

// ---------------------------------------------------------------- OCV table
TEST(OcvTable, NodesMatchTheP2DCellOpenCircuitVoltage) {
  const auto p = battery::smith_cell();
  const battery::OcvTable table = battery::make_ocv_table(p);
  ASSERT_EQ(table.size(), 101);
  for (double soc : {1.0, 0.9, 0.8, 0.65, 0.5, 0.2, 0.03, 0.0}) {
    SCOPED_TRACE(soc);
    auto run = testing::simulate(build_cell_discharge(0.0, soc), options(10.0, 10.0, 1e-10, 1e-12), {"cell.v"});
    for (double v : run.column("cell.v")) EXPECT_NEAR(table.voltage(soc), v, 1e-6);
  }
  // docs/references/battery.md §1.1.
  EXPECT_NEAR(table.voltage(1.0), 3.8922, 0.5e-4);
  EXPECT_NEAR(table.voltage(0.8), 3.7649, 0.5e-4);
  EXPECT_NEAR(table.voltage(0.0), 3.3792, 0.5e-4);
}

TEST(OcvTable, InterpolationErrorAndSlopeAgainstTheExactCurve) {
  const auto p = battery::smith_cell();
  const battery::OcvTable table = battery::make_ocv_table(p);
  // Between nodes: linear interpolation of a curve whose curvature is largest
  // near 0 % (U_n's exp(15 (0.06 - x)) term and U_p's y^115 term).
  double worst_v = 0, worst_v_above_10 = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double s = k / 2000.0;
    const double err = std::abs(table.voltage(s) - battery::ocv_at_soc(p, s));
    worst_v = std::max(worst_v, err);
    if (s >= 0.1) worst_v_above_10 = std::max(worst_v_above_10, err);
  }
  EXPECT_LT(worst_v_above_10, 2e-4);
  EXPECT_LT(worst_v, 1e-3);
  // Node slopes: exact AD derivative against central differences of the
  // P2D's OCV function.
  double worst_slope = 0;
  for (int k = 1; k < 100; ++k) {
    const double s = k / 100.0, h = 1e-6;
    const double fd = (battery::ocv_at_soc(p, s + h) - battery::ocv_at_soc(p, s - h)) / (2 * h);
    EXPECT_NEAR(table.slope(s), fd, 1e-6 * std::max(1.0, std::abs(fd))) << s;
    worst_slope = std::max(worst_slope, std::abs(table.slope(s) - fd));
  }
  // The Smith OCV rises with SOC everywhere.
  for (int k = 0; k <= 100; ++k) EXPECT_GT(table.node_slopes()[k], 0.0) << k;
  // AD through voltage(): the secant slope of the segment; through slope():
  // the interpolated node derivative.
  Dual<1> s(0.805);
  s.d[0] = 1.0;
  const Dual<1> v = table.voltage(s), dv = table.slope(s);
  EXPECT_NEAR(v.d[0], (table.voltage(0.81) - table.voltage(0.80)) / 0.01, 1e-9);
  EXPECT_NEAR(dv.v, 0.5 * (table.slope(0.80) + table.slope(0.81)), 1e-12);
  std::cout << "OCV table 101 nodes: worst interpolation error " << worst_v * 1e3 << " mV (above 10 % SOC "
            << worst_v_above_10 * 1e3 << " mV), worst node slope error " << worst_slope << " V; dV/dSOC(80 %) = "
            << table.slope(0.8) << " V\n";
}

TEST(OcvTable, LithiumConservingPathIsTheRestVoltageOfADischargedP2DCell) {
  const auto p = battery::smith_cell();
  // 1C for 1800 s from 100 %: the P2D's own lithium bookkeeping gives
  // (soc, soc_n); the rest voltage of those bulk stoichiometries is what the
  // lithium-conserving table predicts from soc alone.
  auto run = testing::simulate(build_cell_discharge(1.0, 1.0, kCoarse), options(1800.0, 600.0, 1e-8, 1e-10),
                               {"cell.soc", "cell.soc_n"});
  const auto soc = run.column("cell.soc"), soc_n = run.column("cell.soc_n");
  const battery::OcvTable cons = battery::make_ocv_table(p, {.path = OcvPath::LithiumConserving});
  for (std::size_t k = 0; k < soc.size(); ++k) {
    const double x = p.neg.theta_0 + soc_n[k] * (p.neg.theta_100 - p.neg.theta_0);
    const double y = p.pos.theta_0 + soc[k] * (p.pos.theta_100 - p.pos.theta_0);
    const double rest = battery::U_p(y) - battery::U_n(x);
    EXPECT_NEAR(battery::cell_ocv(p, soc[k], OcvPath::LithiumConserving), rest, 1e-8) << k;
    EXPECT_NEAR(cons.voltage(soc[k]), rest, 2e-4) << k;  // table interpolation
  }
  // Anchored at 100 %, the anode ends at Dualfoil's x = 0.2158 when the cathode window is used up.
  double x = 0, y = 0;
  battery::stoichiometries_at_soc(p, 0.0, OcvPath::LithiumConserving, 1.0, x, y);
  EXPECT_NEAR(x, 0.2158, 1e-4);
  // The two paths agree at the anchor and part below it.
  double worst_above_70 = 0;
  for (int k = 70; k <= 100; ++k)
    worst_above_70 = std::max(worst_above_70, std::abs(cons.node_voltages()[k] - battery::make_ocv_table(p).node_voltages()[k]));
  EXPECT_LT(worst_above_70, 5e-3);
  std::cout << "OCV windows vs lithium-conserving path: " << (battery::ocv_at_soc(p, 0.0) - cons.voltage(0.0)) * 1e3
            << " mV at 0 %, " << (battery::ocv_at_soc(p, 0.5) - cons.voltage(0.5)) * 1e3 << " mV at 50 %, worst "
            << worst_above_70 * 1e3 << " mV above 70 %\n";
}

// ---------------------------------------------------------------- scaled pack
TEST(ScaledPack, NsTimesNpScalingIsExactAgainstASingleCellDischarge) {
  const int Ns = 3, Np = 2;
  const std::vector<std::string> cols{"pack.scale.v", "pack.scale.i", "pack.cell.v", "pack.cell.i", "pack.cell.soc"};
  auto pack = testing::simulate(build_pack_discharge(Ns, Np, 1.0, 1.0, kCoarse), options(4500.0, 60.0), cols);
  auto cell = testing::simulate(build_cell_discharge(1.0, 1.0, kCoarse), options(4500.0, 60.0), {"cell.v", "cell.soc"});
  // Both stop at the cell's 2.8 V cut-off (pack: 3 x 2.8 V), at the same time.
  EXPECT_NE(pack.simulation->stop_reason().find("v_min = 2.8 V"), std::string::npos) << pack.simulation->stop_reason();
  EXPECT_NEAR(pack.simulation->time(), cell.simulation->time(), 1e-3 * cell.simulation->time());
  const auto vp = pack.column("pack.scale.v"), ip = pack.column("pack.scale.i"), vc_in = pack.column("pack.cell.v"),
             ic_in = pack.column("pack.cell.i"), soc_p = pack.column("pack.cell.soc");
  const auto vc = cell.column("cell.v"), soc_c = cell.column("cell.soc");
  const std::size_t n = std::min(vp.size(), vc.size()) - 1;  // the last rows are the two (nearby) stops
  ASSERT_GT(n, 50u);
  double worst = 0;
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(pack.times()[k], cell.times()[k], 1e-9);
    EXPECT_NEAR(vp[k], Ns * vc_in[k], 1e-9) << k;          // the scaler's relation, exact
    EXPECT_NEAR(ip[k], Np * 6.0, 1e-9) << k;               // pack current Np x 1C
    EXPECT_NEAR(ic_in[k], 6.0, 1e-9) << k;                 // cell current = pack current / Np
    EXPECT_NEAR(vp[k], Ns * vc[k], 1e-6) << "t = " << cell.times()[k];  // against the single cell run
    EXPECT_NEAR(soc_p[k], soc_c[k], 1e-8) << k;
    worst = std::max(worst, std::abs(vp[k] - Ns * vc[k]));
  }
  std::cout << "ScaledPack 3s2p vs single cell x 3: worst |dV| = " << worst * 1e6 << " uV over " << n
            << " points; cut-off " << pack.simulation->time() << " s vs " << cell.simulation->time() << " s\n";
}

TEST(ScaledPack, AMissingPackGroundIsStillReported) {
  // The scaler has no hidden reference: without a Ground the assembly fails.
  Composite sys("floating");
  auto& pack = sys.add<battery::ScaledPack>("pack", 2, 1, battery::smith_cell(), kCoarse);
  auto& load = sys.add<electrical::ConstantCurrent>("load", 6.0);
  sys.connect(load.p, pack.p);
  sys.connect(load.n, pack.n);
  EXPECT_THROW(Assembly a(sys), ModelError);
}

// ---------------------------------------------------------------- series string
TEST(SeriesString, IdenticalCellsInSeriesEqualTheScaledPack) {
  const int K = 3;
  std::vector<std::string> cols{"string.cell0.v", "string.cell1.v", "string.cell2.v"};
  auto string = testing::simulate(build_series_string(K, 1.0, 1.0, 0.0, kCoarse), options(3000.0, 100.0), cols);
  auto pack = testing::simulate(build_pack_discharge(K, 1, 1.0, 1.0, kCoarse), options(3000.0, 100.0), {"pack.scale.v"});
  const auto vp = pack.column("pack.scale.v");
  const auto v0 = string.column(cols[0]), v1 = string.column(cols[1]), v2 = string.column(cols[2]);
  ASSERT_EQ(v0.size(), vp.size());
  double worst = 0;
  for (std::size_t k = 0; k < vp.size(); ++k) {
    EXPECT_NEAR(v0[k] + v1[k] + v2[k], vp[k], 1e-6) << "t = " << pack.times()[k];
    EXPECT_NEAR(v0[k], v1[k], 1e-9);
    EXPECT_NEAR(v0[k], v2[k], 1e-9);
    worst = std::max(worst, std::abs(v0[k] + v1[k] + v2[k] - vp[k]));
  }
  std::cout << "3 individual cells vs ScaledPack(3, 1): worst |dV| = " << worst * 1e6 << " uV\n";
}

TEST(SeriesString, WithSpreadTheSmallestCellEndsTheDischarge) {
  const int K = 4;
  auto model = build_series_string(K, 1.0, 1.0, 0.03, kCoarse, 7);
  const auto cells = battery::spread_cells(battery::smith_cell(), K, 0.03, 7);
  int smallest = 0;
  for (int k = 1; k < K; ++k)
    if (cells[k].area < cells[smallest].area) smallest = k;
  Assembly a(*model);
  Simulation sim(a, options(4500.0, 100.0, 1e-6, 1e-8));
  sim.run();
  const std::string who = "string.cell" + std::to_string(smallest);
  // The lowest-capacity cell hits 2.8 V first and stops the string.
  EXPECT_NE(sim.stop_reason().find("'" + who + "'"), std::string::npos) << sim.stop_reason();
  EXPECT_NE(sim.stop_reason().find("v_min"), std::string::npos) << sim.stop_reason();
  const double I = 6.0, t = sim.time();
  double sum = 0;
  for (int k = 0; k < K; ++k) {
    const std::string c = "string.cell" + std::to_string(k);
    const double soc = sim.y()[a.find(c + ".soc")];
    // Coulomb counting per cell with its own capacity.
    EXPECT_NEAR(soc, 1.0 - I * t / 3600.0 / battery::window_capacity_Ah(cells[k].pos, cells[k].area), 1e-6) << c;
    sum += sim.y()[a.find(c + ".v")];
  }
  EXPECT_NEAR(sum, sim.y()[a.find("load.p.v")] - sim.y()[a.find("load.n.v")], 1e-9);
}

// ---------------------------------------------------------------- paper pack
TEST(PaperPack, TwentyEightSmithCellsScaledToTenAh) {
  const battery::PackParams pk = battery::paper_pack();
  EXPECT_EQ(pk.n_series, 28);
  EXPECT_EQ(pk.n_parallel, 1);
  EXPECT_NEAR(pk.capacity_Ah(), 10.0, 1e-12);
  EXPECT_NEAR(pk.cell.area, 1.0452 * 10.0 / battery::window_capacity_Ah(battery::smith_cell().pos, 1.0452), 1e-12);
  EXPECT_NEAR(pk.cell.area, 1.7364, 1e-4);
  const double v80 = pk.ocv(0.8);
  EXPECT_NEAR(v80, 105.42, 0.01);
  EXPECT_LT(std::abs(v80 - 103.9) / 103.9, 0.016);  // the paper's LQ voltage, within 1.6 %
  const battery::OcvTable t = battery::pack_ocv_table(pk);
  EXPECT_NEAR(t.voltage(0.8), v80, 1e-9);
  EXPECT_NEAR(t.slope(0.8), 28 * battery::cell_ocv_slope(pk.cell, 0.8), 1e-9);
  // The P2D pack at open circuit, 80 %: 28 x the cell OCV.
  auto run = testing::simulate(build_paper_pack_discharge(0.0, 0.8, kCoarse), options(10.0, 10.0, 1e-10, 1e-12),
                               {"pack.scale.v"});
  EXPECT_NEAR(run.column("pack.scale.v")[0], v80, 1e-6);
  // At 1C = 10 A from 80 %: the pack loses 1 % SOC per 36 s and the cell sees 10 A.
  auto d = testing::simulate(build_paper_pack_discharge(1.0, 0.8, kCoarse), options(360.0, 360.0, 1e-8, 1e-10),
                             {"pack.scale.v", "pack.cell.i", "pack.cell.soc"});
  EXPECT_NEAR(d.column("pack.cell.i").back(), 10.0, 1e-9);
  EXPECT_NEAR(d.column("pack.cell.soc").back(), 0.7, 1e-8);
  std::cout << "paper pack 28s1p, A = " << pk.cell.area << " m2: " << pk.capacity_Ah() << " Ah, OCV(80 %) = " << v80
            << " V (paper 103.9 V), OCV(50 %) = " << pk.ocv(0.5) << " V, OCV(100 %) = " << pk.ocv(1.0)
            << " V, dV/dSOC(80 %) = " << t.slope(0.8) << " V; 1C from 80 %: V(0) = " << d.column("pack.scale.v")[0]
            << " V, V(360 s) = " << d.column("pack.scale.v").back() << " V\n";
}

}  // namespace
}  // namespace fchps

namespace fchps {
namespace {

TEST(PackScaler, IsolatedADJacobianMatchesFiniteDifferences) {
  battery::PackScaler s("scale", 28.0, 2.0);
  Assembly a = Assembly::isolated(s);
  const int n = a.size();
  std::vector<double> y(n), yp(n, 0.0), ca(n, 1.0), cb(n, 3.0);
  for (int j = 0; j < n; ++j) y[j] = 0.7 + 0.1 * j;
  std::vector<double> ad(a.pattern().nnz()), fd(a.pattern().nnz());
  a.jacobian(0.0, y.data(), yp.data(), ca.data(), cb.data(), ad.data());
  a.jacobian_fd(0.0, y.data(), yp.data(), ca.data(), cb.data(), fd.data(), /*central=*/true);
  for (int64_t k = 0; k < a.pattern().nnz(); ++k) EXPECT_NEAR(ad[k], fd[k], 1e-7 * std::max(1.0, std::abs(ad[k])));
}

}  // namespace
}  // namespace fchps
