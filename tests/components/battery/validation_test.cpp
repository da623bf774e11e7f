// Validation of the P2D cell (components/battery/p2d_cell.hpp) beyond the
// checks of battery_test.cpp, following docs/references/battery.md
// §5: observed order of spatial convergence at 10C (check 5), the
// end of a 40C discharge (Smith & Wang 2006, qualitative), the DFN -> SPM
// limit as the conductivities grow (check 4, "consistency"), relaxation to
// the bulk OCV after a pulse read from a CSV current profile (check 4,
// "rest"), and a 1C charge (Coulomb counting and lithium conservation, as
// checks 1 and 3, with the current reversed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <string>
#include <vector>

#include "fchps/components/battery/ocv_table.hpp"
#include "fchps/components/battery/p2d_cell.hpp"
#include "fchps/components/battery/smith_cell.hpp"
#include "fchps/components/battery/spm.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "components/battery/cell_support.hpp"
#include "support.hpp"
#include "fchps/systems/battery_systems.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

using battery::P2DCell;
using battery::P2DMesh;

using namespace battery_testing;

// Value of a recorded column at time t (linear between outputs).
double at_time(const std::vector<double>& t, const std::vector<double>& v, double tq) {
  if (tq <= t.front()) return v.front();
  for (std::size_t k = 1; k < t.size(); ++k)
    if (t[k] >= tq) return v[k - 1] + (v[k] - v[k - 1]) * (tq - t[k - 1]) / (t[k] - t[k - 1]);
  return v.back();
}

// ---------------------------------------------------------------- 1. mesh convergence
// docs/references/battery.md §5.5: the Smith cell is a weak convergence test at 1C (Dualfoil
// moves <= 10 uV between 10/5/10 and 80/40/80), so refine at 10C. Three
// meshes, every spacing halved at once: x cells 6/3/6 -> 12/6/12 -> 24/12/24
// and radial nodes 6 -> 11 -> 21 on the uniform radial grid (dr = R / (n_r -
// 1) halves; the default matched grid is no family of halved spacings, and
// battery_accuracy_test.cpp measures its error against a converged
// reference instead). The observed
// order p = log2(|Q_h - Q_h/2| / |Q_h/2 - Q_h/4|) of the delivered capacity
// (to the 2.8 V cut-off) and of the voltage at t = 150 s must be near the
// scheme's 2 (cell-centred FV with harmonic face coefficients in x,
// vertex-centred FV in r). Tight tolerances keep the time error well below
// the finest mesh difference. Measured: 3.9853 / 3.8723 / 3.8442 Ah
// (Richardson 3.8350 Ah), p = 2.009; V(150 s) 3.35359 / 3.33464 / 3.32995 V,
// p = 2.018.
struct TenCResult {
  double capacity_Ah, v150;
};
TenCResult ten_c(P2DMesh mesh) {
  auto model = build_cell_discharge(10.0, 1.0, mesh);
  SolverOptions o = options(400.0, 0.0, 1e-10, 1e-12);
  o.output_times = {150.0};
  auto run = testing::simulate(std::move(model), o, {"cell.v"});
  EXPECT_NE(run.simulation->stop_reason().find("v_min"), std::string::npos) << run.simulation->stop_reason();
  const auto& t = run.times();
  double v150 = NAN;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (std::abs(t[k] - 150.0) < 1e-9) v150 = run.column("cell.v")[k];
  return {60.0 * run.simulation->time() / 3600.0, v150};
}

double observed_order(double coarse, double medium, double fine) {
  return std::log2(std::abs(coarse - medium) / std::abs(medium - fine));
}

TEST(P2DValidation, TenCMeshRefinementShowsSecondOrderConvergence) {
  const auto U = battery::RadialSpacing::Uniform;
  const P2DMesh meshes[3] = {{6, 3, 6, 6, U}, {12, 6, 12, 11, U}, {24, 12, 24, 21, U}};
  TenCResult r[3];
  for (int k = 0; k < 3; ++k) r[k] = ten_c(meshes[k]);
  const double p_cap = observed_order(r[0].capacity_Ah, r[1].capacity_Ah, r[2].capacity_Ah);
  const double p_v = observed_order(r[0].v150, r[1].v150, r[2].v150);
  // Richardson extrapolation with the observed order.
  const double q_inf = r[2].capacity_Ah + (r[2].capacity_Ah - r[1].capacity_Ah) / (std::pow(2.0, p_cap) - 1.0);
  std::cout << std::setprecision(8) << "10C capacity to 2.8 V: " << r[0].capacity_Ah << " / " << r[1].capacity_Ah
            << " / " << r[2].capacity_Ah << " Ah (extrapolated " << q_inf << "), observed order " << p_cap << "\n"
            << "10C V(150 s): " << r[0].v150 << " / " << r[1].v150 << " / " << r[2].v150 << " V, observed order "
            << p_v << "\n";
  EXPECT_GT(p_cap, 1.5);
  EXPECT_LT(p_cap, 2.6);
  EXPECT_GT(p_v, 1.5);
  EXPECT_LT(p_v, 2.6);
  // The differences shrink (no accidental cancellation) and are physical.
  EXPECT_GT(std::abs(r[0].capacity_Ah - r[1].capacity_Ah), std::abs(r[1].capacity_Ah - r[2].capacity_Ah));
  EXPECT_LT(std::abs(r[2].capacity_Ah - q_inf) / q_inf, 1e-2);
}

// ---------------------------------------------------------------- 2. 40C
// docs/references/battery.md §5 (Smith & Wang 2006, qualitative): at rates up to 40C the
// discharge ends as the negative electrode's surface approaches depletion.
// What this parameter set shows at 40C (240 A), measured on the 24/12/24 x
// 21 mesh with the default matched radial grid (the default 12/12/12 x 11
// stops within 0.1 % of it, at 15.51 s, and of the converged reference,
// 15.52 s; the old uniform 11-node grid stopped 29 % late, at 20.0 s: what
// 40C needs is the radial resolution of the surface layer,
// docs/battery-accuracy.md):
//  * the 2.8 V cut-off ends the run after ~15.5 s (1.03 Ah), with no
//    concentration root: no surface leaves (1e-4, 1 - 1e-4) and c_e stays
//    above 400 mol/m3;
//  * the anode surface is near depletion only at the separator side
//    (theta_se 0.072 there, 0.151 at the collector: a reaction front), while
//    the anode bulk has hardly moved (0.60 on average, from 0.676): the discharge
//    is limited by solid diffusion in the anode (surface - bulk ~ 0.5), and
//    U_n at the depleted front has risen by ~0.14 V;
//  * unlike at 10C (battery_test.cpp: cathode surface 0.98, U_p's dive
//    crosses 2.8 V, anode surfaces uniformly ~0.05), the cathode surface is
//    far from saturation (<= 0.94) and the cell is 83 % full: the rest of
//    the drop is R_f I / A = 0.46 V and ~0.18 V across the polarised
//    electrolyte (c_e from ~2000 to ~400 mol/m3).
// So the check is asserted in its "approaches depletion" form at the front.
TEST(P2DValidation, FortyCDischargeEndsWithTheAnodeSurfaceNearDepletionAtTheSeparator) {
  auto model = build_cell_discharge(40.0, 1.0, {24, 12, 24, 21});
  const auto& c = cell_of(*model);
  Assembly a(*model);
  Simulation sim(a, options(100.0, 100.0, 1e-7, 1e-9));
  sim.run();
  const Probe y{a, sim.y()};
  const auto& m = c.mesh();
  double th_n_max = 0, th_n_min = 1, bulk_n = 0, th_p_max = 0, ce_min = 1e9, ce_max = 0;
  for (int i = 0; i < m.n_neg; ++i) {
    th_n_max = std::max(th_n_max, y("theta_se_n", i));
    th_n_min = std::min(th_n_min, y("theta_se_n", i));
    bulk_n += y("theta_n", i) / m.n_neg;
  }
  for (int i = 0; i < m.n_pos; ++i) th_p_max = std::max(th_p_max, y("theta_se_p", i));
  for (int i = 0; i < m.cells(); ++i) ce_min = std::min(ce_min, y("c_e", i)), ce_max = std::max(ce_max, y("c_e", i));
  std::cout << "40C: stop at t = " << sim.time() << " s (" << 240.0 * sim.time() / 3600 << " Ah): " << sim.stop_reason()
            << "\n  anode surface theta in [" << th_n_min << ", " << th_n_max << "], bulk " << bulk_n
            << "; cathode surface max " << th_p_max << "; soc " << y("soc") << "; c_e in [" << ce_min << ", "
            << ce_max << "] mol/m3\n";
  EXPECT_NE(sim.stop_reason().find("v_min = 2.8 V"), std::string::npos) << sim.stop_reason();
  EXPECT_LT(sim.time(), 25.0);
  // Near depletion at the separator side (the last anode cell), not at the collector.
  EXPECT_LT(y("theta_se_n", m.n_neg - 1), 0.1);
  EXPECT_EQ(th_n_min, y("theta_se_n", m.n_neg - 1));
  EXPECT_GT(th_n_max, th_n_min + 0.05);
  // The anode bulk still well above: diffusion, not lithium, is exhausted.
  EXPECT_GT(bulk_n, 0.5);
  EXPECT_GT(bulk_n, th_n_min + 0.4);
  // The cathode is neither saturated nor used up.
  EXPECT_LT(th_p_max, 0.96);
  EXPECT_GT(y("soc"), 0.75);
  // The electrolyte is strongly polarised but not depleted.
  EXPECT_GT(ce_min, 100.0);
  EXPECT_GT(ce_max / ce_min, 3.0);
}

// ---------------------------------------------------------------- 3. DFN -> SPM
// Scale the solid conductivities sigma_n, sigma_p, the electrolyte
// conductivity and the electrolyte diffusivity D_e by a factor F. kappa_b is
// the b of kappa = 1.58 c exp(b c^1.4) (c in mol/L), not a multiplier:
// b + ln(F) / 1.2^1.4 multiplies kappa by F exactly at c_e0 = 1.2 M, and with
// D_e x F the electrolyte stays at c_e0 as F grows, so the scaling becomes
// exact in the limit. The SPM (SpmCell<11>, the cathode particle discretised
// as the P2D's 11-node particles on the uniform radial grid, which the P2D
// side uses here) gets the same scaled CellParams, so its lumped R_ohm
// shrinks as 1/F too.
//
// The SPM is not the DFN's exact limit in the anode: it has no anode
// particle state, only the quasi-steady parabolic profile (surface = bulk -
// j R / (5 D_s c_max)), which is reached after the particle's transient
// (slowest mode R^2 / (4.49^2 D_s) = 250 s) and differs from the P2D's 11
// node particle by its discretisation. With the Smith D_s_n that leaves a
// floor, measured: 5.8 mV at the start of the discharge, 0.07 mV after
// 1200 s, reached already at F = 10. To see the conductivity limit itself,
// the first series makes the anode particles 100x faster in both models
// (D_s_n x 100: the closure error and the transient fall 100x); the second
// keeps the Smith D_s_n and checks the gap after the transient.
battery::CellParams scaled(double F, double ds_factor) {
  battery::CellParams c = battery::smith_cell();
  c.neg.sigma *= F;
  c.pos.sigma *= F;
  c.D_e *= F;
  c.kappa_exponent_coeff += std::log(F) / std::pow(c.c_e0 * 1e-3, 1.4);
  c.neg.D_s *= ds_factor;
  return c;
}

struct Gap {
  // max |V_P2D - V_SPM| over [0, 3000] s, and over [1200 s / ds_factor, 3000 s],
  // after the anode particle's transient.
  double full, late;
};
Gap dfn_spm_gap(double F, double ds_factor) {
  const battery::CellParams c = scaled(F, ds_factor);
  auto p2d = build_cell_discharge(1.0, 1.0, {6, 3, 6, 11, battery::RadialSpacing::Uniform});
  p2d->set_parameter("cell.sigma_n", c.neg.sigma);
  p2d->set_parameter("cell.sigma_p", c.pos.sigma);
  p2d->set_parameter("cell.D_e", c.D_e);
  p2d->set_parameter("cell.kappa_b", c.kappa_exponent_coeff);
  p2d->set_parameter("cell.D_s_n", c.neg.D_s);
  auto spm = std::make_unique<Composite>("spm");
  auto& cell = spm->add<battery::SpmCell<11>>("cell", c, 1.0);
  auto& load = spm->add<electrical::ConstantCurrent>("load", 6.0);
  auto& ground = spm->add<electrical::Ground>("ground");
  spm->connect(load.p, cell.p);
  spm->connect(load.n, cell.n);
  spm->connect(cell.n, ground.p);
  auto a = testing::simulate(std::move(p2d), options(3000.0, 50.0, 1e-9, 1e-11), {"cell.v"});
  auto b = testing::simulate(std::move(spm), options(3000.0, 50.0, 1e-9, 1e-11), {"cell.v"});
  const auto va = a.column("cell.v"), vb = b.column("cell.v");
  EXPECT_EQ(va.size(), vb.size());
  Gap g{0, 0};
  for (std::size_t k = 0; k < std::min(va.size(), vb.size()); ++k) {
    const double d = std::abs(va[k] - vb[k]);
    g.full = std::max(g.full, d);
    if (a.times()[k] >= 1200.0 / ds_factor) g.late = std::max(g.late, d);
  }
  return g;
}

TEST(P2DValidation, DfnApproachesTheSpmAsConductivitiesGrow) {
  const double factors[] = {1.0, 10.0, 100.0, 1000.0};
  std::vector<Gap> fast, smith;
  for (double F : factors) {
    fast.push_back(dfn_spm_gap(F, 100.0));
    smith.push_back(dfn_spm_gap(F, 1.0));
    std::cout << "1C, sigma, kappa, D_e x " << F << ": max |V_P2D - V_SPM| over [0, 3000] s = "
              << fast.back().full * 1e3 << " mV (D_s_n x 100; " << fast.back().late * 1e3 << " mV after 12 s), " << smith.back().full * 1e3
              << " mV (Smith D_s_n; " << smith.back().late * 1e3 << " mV after 1200 s)\n";
  }
  // Fast anode particles, after their 12 s transient: the gap falls at every
  // step, to the microvolt range.
  for (std::size_t k = 1; k < fast.size(); ++k) EXPECT_LT(fast[k].late, 0.5 * fast[k - 1].late) << factors[k];
  EXPECT_GT(fast.front().late, 0.5e-3);  // a real DFN-SPM difference at F = 1
  EXPECT_LT(fast.back().late, 5e-6);
  // Smith D_s_n: after the anode transient the gap falls >10x by F = 10 and
  // stays at the closure floor.
  EXPECT_LT(smith[1].late, 0.1 * smith[0].late);
  for (std::size_t k = 1; k < smith.size(); ++k) EXPECT_LT(smith[k].late, 0.15e-3) << factors[k];
}

// ---------------------------------------------------------------- 4. pulse / rest from CSV
std::string pulse_csv() {
  // The repository's profile next to this file; a copy in the temp dir if
  // the sources are not where __FILE__ says (an out-of-tree build).
  const auto here = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "data" / "pulse_profile.csv";
  if (std::filesystem::exists(here)) return here.string();
  const auto tmp = std::filesystem::temp_directory_path() / "fchps_pulse_profile.csv";
  std::ofstream(tmp) << "time_s,current_A\n0,30\n120,0\n3720,-30\n3780,0\n";
  return tmp.string();
}

TEST(P2DValidation, PulseFromCsvThenRestRelaxesToTheBulkOcv) {
  const double soc0 = 0.8, I = 30.0;
  auto model = build_cell_profile(pulse_csv(), soc0, {6, 3, 6, 11});
  const auto p = battery::smith_cell();
  const double Qp = cell_of(*model).capacity_cathode_Ah() * 3600.0;
  auto run = testing::simulate(std::move(model), options(5580.0, 10.0, 1e-9, 1e-11),
                               {"cell.v", "cell.i", "cell.soc", "cell.soc_n", "profile.y"});
  const auto& t = run.times();
  const auto v = run.column("cell.v"), i = run.column("cell.i"), soc = run.column("cell.soc"),
             soc_n = run.column("cell.soc_n");
  EXPECT_TRUE(run.simulation->stop_reason().empty()) << run.simulation->stop_reason();
  ASSERT_NEAR(t.back(), 5580.0, 1e-9);
  // Bulk OCV: the anode follows the lithium the cathode gives or takes from
  // the uniform start at soc0 (OcvPath::LithiumConserving, anchor soc0); the
  // Windows path would put the anode at soc, not at soc_n.
  auto bulk_ocv = [&](double s) { return battery::cell_ocv(p, s, battery::OcvPath::LithiumConserving, soc0); };
  // Sign: a positive profile value discharges (cell.i = +30 A, soc falls by I t / Q_p).
  const double soc_pulse = at_time(t, soc, 120.0);
  EXPECT_NEAR(at_time(t, i, 60.0), I, 1e-9);
  EXPECT_NEAR(soc_pulse, soc0 - I * 120.0 / Qp, 1e-8);
  EXPECT_LT(at_time(t, v, 60.0), bulk_ocv(at_time(t, soc, 60.0)) - 0.05);  // below the OCV while discharging
  EXPECT_NEAR(at_time(t, i, 3750.0), -I, 1e-9);  // the negative value charges
  EXPECT_GT(at_time(t, v, 3750.0), bulk_ocv(at_time(t, soc, 3750.0)) + 0.05);
  EXPECT_NEAR(soc.back(), soc_pulse + I * 60.0 / Qp, 1e-8);

  double worst_rise = 0, worst_fall = 0, v_rest1 = 0, v_rest2 = 0, s_rest1 = 0, s_rest2 = 0, sn_rest1 = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (t[k - 1] > 120.0 + 1e-6 && t[k] <= 3720.0 + 1e-6) {  // rest after the discharge pulse: v rises
      EXPECT_EQ(i[k], 0.0);
      EXPECT_GE(v[k], v[k - 1]) << "t = " << t[k];
      worst_rise = std::max(worst_rise, v[k - 1] - v[k]);
      v_rest1 = v[k], s_rest1 = soc[k], sn_rest1 = soc_n[k];
    }
    if (t[k - 1] > 3780.0 + 1e-6) {  // rest after the charge pulse: v falls
      EXPECT_LE(v[k], v[k - 1]) << "t = " << t[k];
      worst_fall = std::max(worst_fall, v[k] - v[k - 1]);
      v_rest2 = v[k], s_rest2 = soc[k];
    }
  }
  const double ocv1 = bulk_ocv(s_rest1), ocv2 = bulk_ocv(s_rest2);
  // The same OCV from the cell's own bulk stoichiometries (soc, soc_n).
  const double x1 = p.neg.theta_0 + sn_rest1 * (p.neg.theta_100 - p.neg.theta_0);
  const double y1 = p.pos.theta_0 + s_rest1 * (p.pos.theta_100 - p.pos.theta_0);
  EXPECT_NEAR(battery::U_p(y1) - battery::U_n(x1), ocv1, 1e-6);
  const double v_end_pulse = at_time(t, v, 120.0);
  std::cout << std::setprecision(7) << "pulse: V(120 s) = " << v_end_pulse << " V; after 1 h rest V = " << v_rest1
            << " V vs bulk OCV " << ocv1 << " V (" << (v_rest1 - ocv1) * 1e3 << " mV; Windows-path OCV "
            << battery::ocv_at_soc(p, s_rest1) << " V); after the charge pulse and 30 min V = " << v_rest2
            << " V vs " << ocv2 << " V (" << (v_rest2 - ocv2) * 1e3 << " mV)\n";
  // Measured: 0.05 uV after the 1 h rest, 2 uV after the 30 min rest (the
  // slowest particle mode, R^2 / (4.49^2 D_s_n) = 250 s, has decayed); "a few
  // mV" would be far too lax a bound.
  EXPECT_LT(std::abs(v_rest1 - ocv1), 0.1e-3);
  EXPECT_LT(std::abs(v_rest2 - ocv2), 0.1e-3);
  // The Windows-path OCV at the same cathode SOC puts the anode at soc, not
  // at soc_n, and is 1 mV off here: the relaxed cell tells the two apart.
  EXPECT_GT(std::abs(battery::ocv_at_soc(p, s_rest1) - v_rest1), 0.5e-3);
  EXPECT_LT(v_rest1, ocv1 + 1e-5);  // approached from below
  EXPECT_GT(v_rest2, ocv2 - 1e-5);  // from above
  EXPECT_GT(ocv1 - v_end_pulse, 20 * std::abs(v_rest1 - ocv1));  // most of the polarisation relaxed
}

// ---------------------------------------------------------------- 5. charge
// 1C (6 A) into the cell from a uniform 20 % state: each bulk SOC rises by
// I t / Q of its electrode (Q_p = 6.02 Ah, Q_n = 7.19 Ah), the anode gains
// exactly I t / F, the total lithium (solid + electrolyte) holds to
// round-off, V rises monotonically and the run ends at the 4.3 V charge
// cut-off (a stop, not an error). Measured: v_max at t = 3751 s with the
// cathode SOC at 1.24 -- past its 100 % window (y = 0.442) by 24 %, since
// 4.3 V is far above the 3.89 V OCV at 100 %; no surface stoichiometry
// root fires first.
TEST(P2DValidation, OneCChargeFromTwentyPercentCountsCoulombsAndConservesLithium) {
  const double soc0 = 0.2, I = 6.0;
  auto model = build_cell_discharge(-1.0, soc0, {12, 6, 12, 11});
  const auto& c = cell_of(*model);
  Assembly a(*model);
  Recorder rec(a, {"cell.v", "cell.soc"});
  Simulation sim(a, options(6000.0, 60.0, 1e-8, 1e-10));
  sim.add_observer(&rec);
  sim.initialize();
  const Inventory inv0 = lithium(c, Probe{a, sim.y()});
  const double Qp = c.capacity_cathode_Ah() * 3600, Qn = c.capacity_anode_Ah() * 3600;
  for (double t = 600.0; t <= 6000.0 && sim.stop_reason().empty(); t += 600.0) {
    sim.advance_to(t);
    const double tt = sim.time();
    const Probe y{a, sim.y()};
    const Inventory inv = lithium(c, y);
    EXPECT_LE(std::abs(inv.total() - inv0.total()) / inv0.total(), 1e-10) << "t = " << tt;
    EXPECT_NEAR((inv.solid_n - inv0.solid_n) / (I * tt / battery::kFaraday), 1.0, 1e-9) << "t = " << tt;
    EXPECT_NEAR(y("soc"), soc0 + I * tt / Qp, 1e-9) << "t = " << tt;
    EXPECT_NEAR(y("soc_n"), soc0 + I * tt / Qn, 1e-9) << "t = " << tt;
    EXPECT_NEAR(y("i"), -I, 1e-9);
  }
  const auto v = rec.column("cell.v");
  for (std::size_t k = 1; k < v.size(); ++k) EXPECT_GT(v[k], v[k - 1]) << "t = " << rec.times()[k];
  std::cout << "1C charge from 20 %: stop at t = " << sim.time() << " s, soc " << sim.y()[a.find("cell.soc")]
            << ", v " << v.back() << " V: " << sim.stop_reason() << "\n";
  EXPECT_NE(sim.stop_reason().find("v_max = 4.3 V"), std::string::npos) << sim.stop_reason();
  EXPECT_NEAR(v.back(), 4.3, 1e-6);
}

}  // namespace
}  // namespace fchps
