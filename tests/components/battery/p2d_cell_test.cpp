// The P2D (Doyle-Fuller-Newman) cell of components/battery against the
// checks of docs/references/battery.md §5: open-circuit
// limit, lithium and charge conservation to round-off, Coulomb counting,
// low-rate OCV tracking, the instantaneous resistance against Newman's
// analytic porous-electrode formula, and the 1C capacity of the reference
// Dualfoil run (6.32 Ah to 2.8 V).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>

#include "fchps/components/battery/p2d_cell.hpp"
#include "fchps/components/battery/smith_cell.hpp"
#include "components/battery/cell_support.hpp"
#include "support.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

using battery::P2DCell;

using namespace battery_testing;

// Reaction current of an electrode, F A sum(a_s j dx) = A sum(a_s i_int dx) [A].
double reaction_current(const P2DCell& c, const Probe& y, bool negative) {
  const int cells = negative ? c.mesh().n_neg : c.mesh().n_pos;
  const double a_s = negative ? 3 * c.eps_s_n() / c.R_s_n() : 3 * c.eps_s_p() / c.R_s_p();
  const double dx = (negative ? c.L_n() : c.L_p()) / cells;
  double s = 0;
  for (int i = 0; i < cells; ++i) s += a_s * dx * y(negative ? "i_int_n" : "i_int_p", i);
  return c.A() * s;
}

// ---------------------------------------------------------------- parameters
// The cell's parameters live in its CellParams: setting one by key changes
// what cell_params() hands to the OCV and reduced-model functions, and a
// refused value changes neither.
TEST(P2DCell, ParametersAreStoredInTheCellsOwnCellParams) {
  P2DCell cell("cell");
  const auto table = battery::smith_cell();
  EXPECT_EQ(cell.cell_params().neg.k, table.neg.k);
  cell.set_parameter("k_n", 2.5e-5);
  cell.set_parameter("L_s", 30e-6);
  cell.set_parameter("a_s_eps_e", 1.0);
  EXPECT_EQ(cell.k_n(), 2.5e-5);
  EXPECT_EQ(cell.cell_params().neg.k, 2.5e-5);
  EXPECT_EQ(cell.cell_params().L_sep, 30e-6);
  EXPECT_TRUE(cell.cell_params().a_s_from_eps_e);
  EXPECT_EQ(cell.cell_params().pos.k, table.pos.k);  // the others as given
  EXPECT_THROW(cell.set_parameter("D_e", -1.0), ModelError);
  EXPECT_EQ(cell.cell_params().D_e, table.D_e);
  EXPECT_EQ(cell.D_e(), table.D_e);
  // A default outside the bounds is refused when the cell is built.
  auto bad = table;
  bad.pos.eps_s = 1.5;
  EXPECT_THROW(P2DCell("bad", bad), ModelError);
}

// The residual's conductivity from ln c_e is the conductivity, value and
// derivative, to a few units of round-off over the range c_e takes.
TEST(SmithCell, ConductivityFromTheLogarithmIsTheConductivity) {
  const double b = battery::smith_cell().kappa_exponent_coeff;
  for (double c = 1.0; c < 5000.0; c *= 1.37) {
    const double k = battery::kappa(c, b);
    EXPECT_NEAR(battery::kappa_from_log(c, std::log(c), b), k, 1e-14 * k) << "c_e = " << c;
    Dual<1> x(c);
    x.d[0] = 1.0;
    const Dual<1> a = battery::kappa(x, b), f = battery::kappa_from_log(x, log(x), b);
    EXPECT_NEAR(f.d[0], a.d[0], 1e-12 * std::abs(a.d[0])) << "c_e = " << c;
  }
}

TEST(SmithCell, ParametersInSIWithTheFourCorrections) {
  const auto p = battery::smith_cell();
  EXPECT_NEAR(battery::specific_area(p.neg, false), 1.74e6, 1.0);              // 3 eps_s / R_s = 1.74e4 1/cm
  EXPECT_NEAR(battery::specific_area(p.neg, p.a_s_from_eps_e) / 1.74e6, 1.0, 1e-12);
  EXPECT_NEAR(battery::kappa(1200.0, p.kappa_exponent_coeff), 0.633, 0.5e-3);  // 0.00633 S/cm
  EXPECT_NEAR(p.neg.k, 1.317e-4, 1e-12);                                       // 13.17 A cm^-2 (mol cm^-3)^-1.5
  EXPECT_NEAR(p.pos.k, 6.784e-5, 1e-12);
  EXPECT_NEAR(p.R_f / p.area, 1.91e-3, 0.005e-3);                              // 20 Ohm cm^2 / 10452 cm^2
  EXPECT_NEAR(battery::window_capacity_Ah(p.pos, p.area), 6.02, 0.005);        // docs/references/battery.md §1.2
  EXPECT_NEAR(battery::window_capacity_Ah(p.neg, p.area), 7.19, 0.005);
  // Smith's i0 at 50 % SOC (x = 0.401, y = 0.689), c_e = 1.2e3: 3.6e-3 and 2.6e-3 A/cm^2.
  auto i0 = [](const battery::ElectrodeParams& e, double th) {
    return e.k * std::sqrt(1200.0 * (1 - th) * e.c_s_max * th * e.c_s_max);
  };
  EXPECT_NEAR(i0(p.neg, 0.401), 36.0, 0.1);
  EXPECT_NEAR(i0(p.pos, 0.689), 26.0, 0.1);

  const auto t = battery::paper_table1();  // as printed
  EXPECT_NEAR(battery::specific_area(t.neg, t.a_s_from_eps_e), 3 * 0.332 / 1e-6, 1e-6);  // 43 % too small
  EXPECT_NEAR(battery::kappa(1200.0, t.kappa_exponent_coeff), 5.68, 0.01);            // 5x too high
  EXPECT_EQ(t.R_f, 0.0);
}

TEST(SmithCell, OpenCircuitPotentialsOfTheTable) {
  // docs/references/battery.md §1.1 (4 decimals).
  struct Row { double soc, x, y, un, up, ocv; };
  const Row rows[] = {{1.0, 0.676, 0.442, 0.0809, 3.9731, 3.8922},
                      {0.8, 0.566, 0.5408, 0.0945, 3.8595, 3.7649},
                      {0.5, 0.401, 0.689, 0.1066, 3.7310, 3.6244},
                      {0.2, 0.236, 0.8372, 0.1276, 3.6294, 3.5019},
                      {0.0, 0.126, 0.936, 0.1779, 3.5571, 3.3792}};
  const auto p = battery::smith_cell();
  for (const Row& r : rows) {
    EXPECT_NEAR(battery::U_n(r.x), r.un, 0.51e-4) << r.soc;
    EXPECT_NEAR(battery::U_p(r.y), r.up, 0.51e-4) << r.soc;
    EXPECT_NEAR(battery::ocv_at_soc(p, r.soc), r.ocv, 0.51e-4) << r.soc;
  }
  // Dualfoil's independent 100 % values: 0.0808678, 3.9730766.
  EXPECT_NEAR(battery::U_n(0.676), 0.0808678, 1e-6);
  EXPECT_NEAR(battery::U_p(0.442), 3.9730766, 1e-6);
  // The same functions on the AD scalar: value and derivative.
  Jet x(0.4);
  x.d[0] = 1.0;
  const Jet u = battery::U_n(x);
  EXPECT_DOUBLE_EQ(u.v, battery::U_n(0.4));
  EXPECT_NEAR(u.d[0], (battery::U_n(0.4 + 1e-6) - battery::U_n(0.4 - 1e-6)) / 2e-6, 1e-6);
}

// ---------------------------------------------------------------- mesh
TEST(P2DCell, DefaultMeshHas300DifferentialStates) {
  auto model = build_cell_discharge(1.0, 1.0);
  Assembly a(*model);
  const auto& c = cell_of(*model);
  EXPECT_EQ(c.mesh().differential_states(), 300);
  EXPECT_EQ(a.differential_count(), 300);  // found by tracing, not declared
  // A custom mesh: (N_n + N_p) N_r + N_x.
  P2DCell small("small", battery::smith_cell(), {4, 3, 5, 6});
  Assembly b = Assembly::isolated(small);
  EXPECT_EQ(b.differential_count(), 9 * 6 + 12);
  std::cout << "default mesh 12/12/12 cells, 11 radial nodes: " << a.size() << " unknowns, "
            << a.differential_count() << " differential, Jacobian nnz " << a.pattern().nnz() << ", "
            << a.max_colors() << " colours, " << a.total_sweeps() << " AD sweeps\n";
}

// ---------------------------------------------------------------- (a) open circuit
TEST(P2DCell, OpenCircuitVoltageIsUpMinusUnAtTheTableSocs) {
  const auto p = battery::smith_cell();
  for (double soc : {1.0, 0.8, 0.5, 0.2, 0.0}) {
    SCOPED_TRACE(soc);
    auto run = testing::simulate(build_cell_discharge(0.0, soc), options(600.0, 100.0, 1e-10, 1e-12),
                                 {"cell.v", "cell.soc", "cell.soc_n"});
    const double x = p.neg.theta_0 + soc * (p.neg.theta_100 - p.neg.theta_0);
    const double y = p.pos.theta_0 + soc * (p.pos.theta_100 - p.pos.theta_0);
    const double ocv = battery::U_p(y) - battery::U_n(x);
    for (double v : run.column("cell.v")) EXPECT_NEAR(v, ocv, 1e-9);
    for (double s : run.column("cell.soc")) EXPECT_NEAR(s, soc, 1e-12);
    if (soc == 1.0) {
      EXPECT_NEAR(run.column("cell.v")[0], 3.8922, 0.5e-4);
    }
    if (soc == 0.0) {
      EXPECT_NEAR(run.column("cell.v")[0], 3.3792, 0.5e-4);
    }
  }
}

// ---------------------------------------------------------------- (b), (c) conservation
TEST(P2DCell, OneCDischargeConservesLithiumAndChargeAndCountsCoulombs) {
  auto model = build_cell_discharge(1.0, 1.0);
  const auto& c = cell_of(*model);
  Assembly a(*model);
  Simulation sim(a, options(3612.0, 301.0, 1e-6, 1e-8));  // the tolerances of the scenario
  sim.initialize();
  const Probe y0{a, sim.y()};
  const Inventory inv0 = lithium(c, y0);
  const double I = 6.0, Qp = c.capacity_cathode_Ah() * 3600, Qn = c.capacity_anode_Ah() * 3600;
  EXPECT_NEAR(inv0.solid_n + inv0.solid_p, 0.5308, 0.5e-4);  // cyclable Li at 100 % (docs/references/battery.md §1.2)
  double worst_total = 0, worst_faraday = 0;
  for (int step = 1; step <= 12; ++step) {
    const double t = 301.0 * step;  // the last output is t = 3612 s
    sim.advance_to(t);
    const Probe y{a, sim.y()};
    const Inventory inv = lithium(c, y);
    worst_total = std::max(worst_total, std::abs(inv.total() - inv0.total()) / inv0.total());
    worst_faraday = std::max(worst_faraday, std::abs(reaction_current(c, y, true) - I) / I);
    // Conservative FV: the totals hold to round-off, not to the tolerance.
    EXPECT_LE(std::abs(inv.total() - inv0.total()) / inv0.total(), 1e-10) << "t = " << t;
    EXPECT_LE(std::abs(inv.electrolyte - inv0.electrolyte) / inv0.electrolyte, 1e-10) << "t = " << t;
    // Faraday: the anode gives up I t / F, the cathode takes it.
    EXPECT_NEAR((inv0.solid_n - inv.solid_n) / (I * t / battery::kFaraday), 1.0, 1e-9) << "t = " << t;
    EXPECT_NEAR((inv.solid_p - inv0.solid_p) / (I * t / battery::kFaraday), 1.0, 1e-9) << "t = " << t;
    // Charge: F A sum(a_s j dx) = I in the anode, -I in the cathode.
    EXPECT_NEAR(reaction_current(c, y, true), I, 1e-9 * I) << "t = " << t;
    EXPECT_NEAR(reaction_current(c, y, false), -I, 1e-9 * I) << "t = " << t;
    // Coulomb counting: each bulk SOC falls by I t / Q of its electrode.
    EXPECT_NEAR(y("soc"), 1.0 - I * t / Qp, 1e-9) << "t = " << t;
    EXPECT_NEAR(y("soc_n"), 1.0 - I * t / Qn, 1e-9) << "t = " << t;
    if (step == 12) {
      // Cathode window exhausted (6.02 Ah); the anode is not (docs/references/battery.md §1.2:
      // Dualfoil has x = 0.2158 at t = 3612 s).
      EXPECT_NEAR(y("soc"), 0.0, 2e-3);
      double xbar = 0;
      for (int i = 0; i < c.mesh().n_neg; ++i) xbar += y("theta_n", i) / c.mesh().n_neg;
      EXPECT_NEAR(xbar, 0.2158, 1e-4);
    }
  }
  std::cout << "1C: worst relative Li drift " << worst_total << ", worst Faraday mismatch " << worst_faraday << "\n";
}

// ---------------------------------------------------------------- (d) low rate
TEST(P2DCell, CFiftyDischargeFollowsTheOpenCircuitVoltage) {
  // C/50 = 0.12 A for 40 h: from 100 % to ~20 % SOC.
  auto run = testing::simulate(build_cell_discharge(1.0 / 50, 1.0), options(40 * 3600.0, 3600.0, 1e-6, 1e-8),
                               {"cell.v", "cell.soc", "cell.soc_n"});
  const auto v = run.column("cell.v"), soc = run.column("cell.soc"), soc_n = run.column("cell.soc_n");
  const auto p = battery::smith_cell();
  double worst = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double x = p.neg.theta_0 + soc_n[k] * (p.neg.theta_100 - p.neg.theta_0);
    const double y = p.pos.theta_0 + soc[k] * (p.pos.theta_100 - p.pos.theta_0);
    const double ocv = battery::U_p(y) - battery::U_n(x);
    EXPECT_LT(v[k], ocv) << "t = " << run.times()[k];  // a discharge is below the OCV of its bulk state
    worst = std::max(worst, ocv - v[k]);
  }
  EXPECT_LT(worst, 3e-3);
  std::cout << "C/50: largest OCV - V = " << worst * 1e3 << " mV\n";
}

// ---------------------------------------------------------------- (e) 1C discharge
// Newman's resistance of a porous electrode with linear kinetics (uniform
// concentrations, i.e. t = 0+): L/(k+s) [1 + (2 + (s/k + k/s) cosh nu) / (nu sinh nu)],
// nu^2 = L^2 (1/k + 1/s) a_s i0 F / (R T). Ohm m^2.
double porous_electrode_resistance(double L, double kappa, double sigma, double a_s, double i0, double f) {
  const double nu = L * std::sqrt((1 / kappa + 1 / sigma) * a_s * i0 * f);
  return L / (kappa + sigma) * (1 + (2 + (sigma / kappa + kappa / sigma) * std::cosh(nu)) / (nu * std::sinh(nu)));
}

TEST(P2DCell, InstantaneousDropMatchesThePorousElectrodeTheory) {
  const auto p = battery::smith_cell();
  const double f = battery::kFaraday / (battery::kGas * p.T), ce = p.c_e0;
  const double k = battery::kappa(ce, p.kappa_exponent_coeff);
  auto i0 = [&](const battery::ElectrodeParams& e) {
    return e.k * std::sqrt(ce * (1 - e.theta_100) * e.c_s_max * e.theta_100 * e.c_s_max);
  };
  const double R_n = porous_electrode_resistance(p.neg.L, std::pow(p.neg.eps_e, 1.5) * k, p.neg.eps_s * p.neg.sigma,
                                                 battery::specific_area(p.neg, false), i0(p.neg), f);
  const double R_p = porous_electrode_resistance(p.pos.L, std::pow(p.pos.eps_e, 1.5) * k, p.pos.eps_s * p.pos.sigma,
                                                 battery::specific_area(p.pos, false), i0(p.pos), f);
  const double R_sep = p.L_sep / (std::pow(p.eps_e_sep, 1.5) * k);
  const double I = 6.0, ocv = battery::ocv_at_soc(p, 1.0);
  auto model = build_cell_discharge(1.0, 1.0);
  Assembly a(*model);
  Simulation sim(a, options(1.0, 1.0, 1e-10, 1e-12));
  sim.initialize();
  const double v0 = Probe{a, sim.y()}("v");
  const double drop_electrochemical = ocv - v0 - I * p.R_f / p.area;
  const double analytic = I / p.area * (R_n + R_sep + R_p);
  EXPECT_NEAR(drop_electrochemical / analytic, 1.0, 0.02);  // 12/12/12 cells resolve the reaction front
  // R_f in series costs exactly I R_f / A = 11.5 mV at 1C (docs/references/battery.md §1.4).
  auto no_rf = build_cell_discharge(1.0, 1.0);
  no_rf->set_parameter("cell.R_f", 0.0);
  Assembly b(*no_rf);
  Simulation sim_b(b, options(1.0, 1.0, 1e-10, 1e-12));
  sim_b.initialize();
  const double v0_no_rf = Probe{b, sim_b.y()}("v");
  EXPECT_NEAR(v0_no_rf - v0, 11.48e-3, 0.01e-3);
  std::cout << "1C t=0: V = " << v0 << " V, OCV - V = " << (ocv - v0) * 1e3 << " mV (R_f " << I * p.R_f / p.area * 1e3
            << " mV, electrochemical " << drop_electrochemical * 1e3 << " mV vs analytic " << analytic * 1e3 << " mV)\n";
}

TEST(P2DCell, OneCDischargeDeliversTheReferenceCapacityAndStopsAtTheCutOff) {
  auto model = build_cell_discharge(1.0, 1.0);
  Assembly a(*model);
  Recorder rec(a, {"cell.v", "cell.soc"});
  SolverOptions o = options(4500.0, 30.0, 1e-6, 1e-8);
  Simulation sim(a, o);
  sim.add_observer(&rec);
  const auto wall = std::chrono::steady_clock::now();
  sim.run();  // ends at the 2.8 V cut-off, a successful stop
  const double t_cut = sim.time();
  EXPECT_NE(sim.stop_reason().find("battery cell 'cell'"), std::string::npos) << sim.stop_reason();
  EXPECT_NE(sim.stop_reason().find("v_min = 2.8 V"), std::string::npos) << sim.stop_reason();
  EXPECT_NEAR(rec.times().back(), t_cut, 1e-9);  // the final state is recorded at the stop
  EXPECT_NEAR(rec.column("cell.v").back(), 2.8, 1e-6);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
  ASSERT_LT(t_cut, 4500.0) << "the 1C discharge did not reach 2.8 V";
  const double capacity = 6.0 * t_cut / 3600.0;
  // Dualfoil on the same cell: 6.32 Ah to 2.8 V at 1C; the cathode passes
  // its window (y = 0.936) and ends near 0.961 (docs/references/battery.md §1.4).
  EXPECT_NEAR(capacity, 6.32, 0.02);
  const double soc_end = sim.y()[a.find("cell.soc")];
  const double y_end = 0.936 - soc_end * 0.494;  // cathode bulk at the cut-off
  EXPECT_NEAR(y_end, 0.961, 0.003);
  const auto v = rec.column("cell.v");
  const auto& t = rec.times();
  for (std::size_t k = 1; k < v.size(); ++k) EXPECT_LT(v[k], v[k - 1]) << "t = " << t[k];  // monotone at constant I
  std::size_t mid = 0;
  while (t[mid] < t_cut / 2) ++mid;
  std::cout << "1C: V(0) = " << v[0] << " V, V(" << t[mid] << " s) = " << v[mid] << " V, cut-off at " << t_cut
            << " s, " << capacity << " Ah, wall " << seconds << " s, " << sim.stats().steps << " steps\n";
}

// Smith & Wang 2006 (docs/references/battery.md §5, qualitative check): at high rate the
// discharge ends with the negative electrode's surface approaching
// depletion: diffusion-limited, with its bulk and most of the cathode window
// unused. (Here the cathode surface also nears saturation, 0.98, and U_p's
// dive is what crosses 2.8 V.)
TEST(P2DCell, TenCDischargeEndsDiffusionLimitedWithTheAnodeSurfaceNearDepletion) {
  auto model = build_cell_discharge(10.0, 1.0);
  Assembly a(*model);
  Simulation sim(a, options(400.0, 400.0, 1e-6, 1e-8));
  sim.run();
  EXPECT_NE(sim.stop_reason().find("v_min"), std::string::npos) << sim.stop_reason();  // the 2.8 V cut-off
  const Probe y{a, sim.y()};
  const auto& m = cell_of(*model).mesh();
  double th_max = 0, bulk = 0;
  for (int i = 0; i < m.n_neg; ++i) {
    th_max = std::max(th_max, y("theta_se_n", i));
    bulk += y("theta_n", i) / m.n_neg;
  }
  std::cout << "10C cut-off at t = " << sim.time() << " s: anode surface theta <= " << th_max << " (bulk " << bulk
            << "), cathode surface " << y("theta_se_p", 0) << ", cathode soc " << y("soc") << "\n";
  EXPECT_LT(th_max, 0.06);      // every anode particle surface near depletion
  EXPECT_GT(bulk, th_max + 0.25);  // while the anode bulk still holds lithium
  EXPECT_GT(y("soc"), 0.25);       // and the cathode window is far from used up
}

// ---------------------------------------------------------------- range guards
// A 40C discharge let past its 2.8 V cut-off empties the anode surface of
// x cell 11 (next to the separator) at about 21.7 s. The bound on each
// surface stoichiometry is one root function over all cells (the lowest
// margin): it must stop the run at the crossing of the first cell to cross,
// and name that cell.
std::string failure_of(Simulation& sim) {
  try {
    sim.run();
  } catch (const SolverError& e) {
    return e.what();
  }
  ADD_FAILURE() << "the run ended without a failure: " << sim.stop_reason();
  return "";
}

TEST(P2DCell, AnEmptiedSurfaceStopsTheRunAtItsFirstCellsCrossing) {
  auto model = build_cell_discharge(40.0, 1.0);
  model->set_parameter("cell.v_min", 0.5);
  model->set_parameter("cell.theta_margin", 1e-3);
  Assembly a(*model);
  Simulation sim(a, options(60.0, 1.0, 1e-6, 1e-8));
  const std::string what = failure_of(sim);
  const Probe y{a, sim.y()};
  const auto& m = cell_of(*model).mesh();
  int lowest = 0;
  for (int k = 1; k < m.n_neg; ++k)
    if (y("theta_se_n", k) < y("theta_se_n", lowest)) lowest = k;
  EXPECT_NEAR(y("theta_se_n", lowest), 1e-3, 1e-7);  // located at the crossing, not a step later
  for (int k = 0; k < m.n_neg; ++k)
    if (k != lowest) {
      EXPECT_GT(y("theta_se_n", k), 1e-3) << "cell " << k;
    }
  const std::string cell = "theta_se_n[" + std::to_string(lowest) + "]";
  EXPECT_NE(what.find("anode surface stoichiometry " + cell), std::string::npos) << what;
  EXPECT_NE(what.find("(depletion)"), std::string::npos) << what;
  EXPECT_GT(y("v"), 0.5);  // before the (lowered) cut-off
}

// With the default margin (1e-4) the same discharge gets closer to the empty
// surface, where the model's voltage runs away upwards within microseconds
// and crosses the charge cut-off: that is not a successful stop but the
// model leaving its range, and the message says so and names the surface.
TEST(P2DCell, AVoltageRunningAwayAgainstTheCurrentIsAFailureNotACutOff) {
  auto model = build_cell_discharge(40.0, 1.0);
  model->set_parameter("cell.v_min", 0.5);
  Assembly a(*model);
  Simulation sim(a, options(60.0, 1.0, 1e-6, 1e-8));
  const std::string what = failure_of(sim);
  EXPECT_TRUE(sim.stop_reason().empty()) << sim.stop_reason();
  EXPECT_NE(what.find("rose to v_max = 4.3 V while discharging"), std::string::npos) << what;
  EXPECT_NE(what.find("theta_se_n["), std::string::npos) << what;
  EXPECT_LT((Probe{a, sim.y()}("theta_se_n", cell_of(*model).mesh().n_neg - 1)), 1e-3);
}

// ---------------------------------------------------------------- Jacobian
TEST(P2DCell, ADJacobianMatchesFiniteDifferencesMidDischarge) {
  auto model = build_cell_discharge(3.0, 1.0);
  Assembly a(*model);
  Simulation sim(a, options(600.0, 600.0, 1e-6, 1e-8));
  sim.run();  // a state with gradients in x and r
  const int n = a.size();
  std::vector<double> y = sim.y(), yp = sim.yp(), ca(n, 1.0), cb(n, 37.5);
  std::vector<double> ad(a.pattern().nnz()), fd(a.pattern().nnz());
  a.jacobian(600.0, y.data(), yp.data(), ca.data(), cb.data(), ad.data());
  a.jacobian_fd(600.0, y.data(), yp.data(), ca.data(), cb.data(), fd.data(), /*central=*/true);
  const auto& P = a.pattern();
  std::vector<double> row_scale(a.equation_count(), 0.0);
  for (int64_t k = 0; k < P.nnz(); ++k) row_scale[P.rowind[k]] = std::max(row_scale[P.rowind[k]], std::abs(ad[k]));
  double worst = 0;
  for (int64_t k = 0; k < P.nnz(); ++k)
    if (row_scale[P.rowind[k]] > 0) worst = std::max(worst, std::abs(ad[k] - fd[k]) / row_scale[P.rowind[k]]);
  EXPECT_LT(worst, 1e-6);
}

// With alpha_a = alpha_c the residual takes one power for i0 and one
// exponential for the Butler-Volmer bracket (e^z - 1/e^z); a cathodic
// coefficient 1e-12 away takes the general form (two powers, two
// exponentials). Mid-discharge, where the rates are far from zero, both
// agree to 1e-9 of each row's scale (the largest |dF/dy_k| y_k,nominal).
TEST(P2DCell, EqualTransferCoefficientsGiveTheGeneralKinetics) {
  auto model = build_cell_discharge(3.0, 1.0);
  Assembly a(*model);
  Simulation sim(a, options(600.0, 600.0, 1e-6, 1e-8));
  sim.run();
  const int n = a.size();
  const std::vector<double> y = sim.y(), yp = sim.yp();
  std::vector<double> equal(a.equation_count()), general(a.equation_count()), J(a.pattern().nnz());
  std::vector<double> ca(n, 1.0), cb(n, 0.0);
  a.residual(600.0, y.data(), yp.data(), equal.data());
  a.jacobian(600.0, y.data(), yp.data(), ca.data(), cb.data(), J.data());
  auto& cell = const_cast<P2DCell&>(cell_of(*model));
  ASSERT_EQ(cell.alpha_a(), cell.alpha_c());
  cell.set_parameter("alpha_c", cell.alpha_c() * (1.0 + 1e-12));
  a.residual(600.0, y.data(), yp.data(), general.data());
  const auto& P = a.pattern();
  std::vector<double> row_scale(a.equation_count(), 0.0);
  for (int c = 0; c < n; ++c)
    for (int64_t k = P.colptr[c]; k < P.colptr[c + 1]; ++k)
      row_scale[P.rowind[k]] = std::max(row_scale[P.rowind[k]], std::abs(J[k]) * a.unknowns()[c].nominal);
  int differing = 0;
  for (int r = 0; r < a.equation_count(); ++r) {
    EXPECT_NEAR(equal[r], general[r], 1e-9 * row_scale[r]) << "row " << r;
    differing += equal[r] != general[r];
  }
  EXPECT_GT(differing, 0) << "the two forms should round differently somewhere";
}

// Away from the physical range (the generic catalog test samples nominal x
// [0.5, 1.5], i.e. stoichiometries above 1) the residual and its AD
// Jacobian stay finite.
TEST(P2DCell, ResidualStaysFiniteOutsideThePhysicalRange) {
  P2DCell cell("x");
  Assembly a = Assembly::isolated(cell);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  const int n = a.size();
  std::vector<double> y(n), yp(n, 0.0), r(a.equation_count()), ca(n, 1.0), cb(n, 1.0), J(a.pattern().nnz());
  for (int trial = 0; trial < 5; ++trial) {
    for (int j = 0; j < n; ++j) y[j] = a.unknowns()[j].nominal * u(rng);
    a.residual(0.0, y.data(), yp.data(), r.data());
    a.jacobian(0.0, y.data(), yp.data(), ca.data(), cb.data(), J.data());
    for (double x : r) ASSERT_TRUE(std::isfinite(x));
    for (double x : J) ASSERT_TRUE(std::isfinite(x));
  }
}

}  // namespace
}  // namespace fchps
