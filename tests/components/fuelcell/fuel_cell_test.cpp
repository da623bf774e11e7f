// The composed 9-state PEM fuel cell system (components/fuelcell) against
// the B1 reference point of docs/references/fuel-cell.md §2 (the § below
// are its sections), the stack's voltage and
// membrane terms by hand, and the load-step scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fchps/components/control/continuous.hpp"
#include "fchps/components/fuelcell/air_flow_controller.hpp"
#include "fchps/components/fuelcell/fuel_cell_system.hpp"
#include "fchps/framework/assembly.hpp"
#include "fchps/framework/solver.hpp"
#include "support.hpp"
#include "fchps/systems/fuelcell_systems.hpp"
#include "fchps/systems/circuits.hpp"

namespace fchps {
namespace {

namespace b1 = fuelcell::pukrushpan2004;
using testing::relative_error;

TEST(FuelCell, NineStatesEmergeFromTheParts) {
  auto model = build_fc_steady();
  Assembly a(*model);
  EXPECT_EQ(a.differential_count(), 9);
  for (const char* s : {"fc.ca.m_O2", "fc.an.m_H2", "fc.ca.m_N2", "fc.shaft.w", "fc.sm.p", "fc.sm.m", "fc.an.m_w",
                        "fc.ca.m_w", "fc.rm.p"}) {
    const int j = a.find(s);
    ASSERT_GE(j, 0) << s;
    EXPECT_TRUE(a.unknowns()[j].differential) << s;
  }
  // Outer ports of the composite.
  fuelcell::FuelCellSystem fc("fc");
  for (const char* p : {"p", "n", "v_cm", "W_cp", "p_sm", "v_st", "lambda_O2", "P_st", "P_cm", "P_net", "omega_cp"})
    EXPECT_NO_THROW(fc.port(p)) << p;
  std::printf("FuelCellSystem + load: %d unknowns (%d differential), %d equations, %lld Jacobian non-zeros, "
              "%d components, %d AD sweeps\n",
              a.size(), a.differential_count(), a.equation_count(), static_cast<long long>(a.pattern().nnz()),
              a.component_count(), a.total_sweeps());
}

struct SteadyPoint {
  std::unique_ptr<Component> model;
  std::unique_ptr<Assembly> a;
  std::unique_ptr<Simulation> sim;
  double operator[](const std::string& name) const { return sim->y()[a->find(name)]; }
  double der(const std::string& name) const { return sim->yp()[a->find(name)]; }
};

SteadyPoint steady(double I, double v_cm, b1::Choices choices = {},
                   const std::vector<std::pair<std::string, double>>& parameters = {}) {
  SteadyPoint s;
  s.model = build_fc_steady(I, v_cm, choices);
  for (const auto& [path, value] : parameters) s.model->set_parameter(path, value);
  s.a = std::make_unique<Assembly>(*s.model);
  s.sim = std::make_unique<Simulation>(*s.a, fc_options(1.0, 0.5));
  s.sim->initialize();
  return s;
}

TEST(FuelCell, ReproducesTheB1ReferencePoint) {
  const auto s = steady(191.0, 164.0);
  const double p_ca = s["fc.ca.port.p_O2"] + s["fc.ca.port.p_N2"] + s["fc.ca.port.p_v"];
  const double p_an = s["fc.an.port.p_H2"] + s["fc.an.port.p_v"];
  struct Check { const char* what; double value, reference; };
  const Check checks[] = {
      {"lambda_O2", s["fc.lambda_O2.lambda"], 2.122},
      {"v_st [V]", s["fc.stack.v_st"], 243.57},
      {"P_st [kW]", s["fc.stack.P_st"] / 1e3, 46.52},
      {"P_cm [kW]", s["fc.P_cm.y"] / 1e3, 6.953},
      {"P_net [kW]", s["fc.P_net.y"] / 1e3, 39.57},
      {"W_cp [g/s]", s["fc.comp.W"] * 1e3, 55.51},
      {"omega_cp [krpm]", s["fc.omega_cp"] * 60 / (2 * M_PI) / 1e3, 80.66},
      {"p_sm [bar]", s["fc.sm.p"] / 1e5, 2.266},
      {"p_ca [bar]", p_ca / 1e5, 2.113},
      {"p_rm [bar]", s["fc.rm.p"] / 1e5, 1.847},
      {"p_an [bar]", p_an / 1e5, 2.117},
      {"p_O2 [bar]", s["fc.ca.port.p_O2"] / 1e5, 0.2021},
      {"p_H2 [bar]", s["fc.an.port.p_H2"] / 1e5, 1.755},
      {"T_cp [K]", s["fc.sm.port.T"], 394.5},  // at steady state T_sm = T_cp,out (§1.5)
      {"I_cm [A]", s["fc.motor.i"], 42.40},
      {"m_O2 [g]", s["fc.ca.m_O2"] * 1e3, 2.2026},
      {"m_H2 [g]", s["fc.an.m_H2"] * 1e3, 0.60256},
      {"m_N2 [g]", s["fc.ca.m_N2"] * 1e3, 13.712},
      {"m_sm [g]", s["fc.sm.m"] * 1e3, 40.040},
      {"m_w,an [g]", s["fc.an.m_w"] * 1e3, 1.1107},
  };
  for (const auto& c : checks) {
    EXPECT_LT(relative_error(c.value, c.reference), 0.005) << c.what << ": " << c.value << " vs " << c.reference;
    std::printf("  %-16s %10.5g   reference %10.5g   (%+.3f %%)\n", c.what, c.value, c.reference,
                100 * (c.value / c.reference - 1));
  }
  // The cathode holds liquid water that is never removed: m_w,ca grows by ~7.1 g/s (§1.14),
  // while the 8 other states are at equilibrium.
  EXPECT_NEAR(s.der("fc.ca.m_w"), 7.1e-3, 0.1e-3);
  EXPECT_EQ(s["fc.omega_cp"], s["fc.shaft.w"]);  // the outer name reads the shaft state
  // Saturated cathode (the smooth vapour cap is within 5 Pa of p_sat here).
  EXPECT_NEAR(s["fc.ca.port.p_v"], gas::p_sat_nguyen_white(b1::T_st), 5.0);
  for (const auto& name : fuelcell::FuelCellSystem::steady_state_names("fc."))
    EXPECT_LT(std::abs(s.der(name)), 1e-9 * std::abs(s[name])) << name;  // per second
  // Mass balances at equilibrium: return-manifold inflow = outflow, anode water in = membrane transport.
  EXPECT_NEAR(s["fc.ca_out.b.W_N2"] + s["fc.rm_out.a.W_N2"] + s["fc.ca_out.b.W_O2"] + s["fc.rm_out.a.W_O2"] +
                  s["fc.ca_out.b.W_v"] + s["fc.rm_out.a.W_v"],
              0.0, 1e-12);
  EXPECT_NEAR(-s["fc.valve.b.W_v"], s["fc.stack.anode.W_v"], 1e-12);
}

TEST(FuelCell, FeedForwardStaticMapMatchesTheReference) {
  // §2: with v_cm = 20.16 + 0.712 I_st, B1 keeps lambda_O2 between
  // 1.88 and 2.09 over 50-300 A, and gives about 235 V at 250 A.
  double lo = 10, hi = 0;
  for (double I : {50.0, 100.0, 150.0, 191.0, 250.0, 300.0}) {
    const auto s = steady(I, 20.16 + 0.712 * I);
    const double lambda = s["fc.lambda_O2.lambda"];
    lo = std::min(lo, lambda);
    hi = std::max(hi, lambda);
    if (I == 250.0) {
      EXPECT_NEAR(s["fc.stack.v_st"], 235.0, 0.01 * 235.0);
    }
    std::printf("  I_st %5.0f A  v_cm %6.2f V  lambda_O2 %.4f  v_st %7.2f V  P_net %6.2f kW\n", I, 20.16 + 0.712 * I,
                lambda, s["fc.stack.v_st"], s["fc.P_net.y"] / 1e3);
  }
  EXPECT_NEAR(lo, 1.88, 0.005);
  EXPECT_NEAR(hi, 2.09, 0.005);
}

// The uncertain items by name (pukrushpan2004::Choices): unknown names and
// numbers are refused with the known ones listed.
TEST(FuelCell, UncertainItemsAreNamedChoices) {
  using b1::CompressorEfficiency;
  using b1::SaturationPressure;
  EXPECT_EQ(b1::choice_named<SaturationPressure>("nguyen-white"), SaturationPressure::NguyenWhite);
  EXPECT_EQ(b1::choice_named<SaturationPressure>("book-polynomial"), SaturationPressure::BookPolynomial);
  EXPECT_EQ(b1::choice_named<SaturationPressure>("ccps"), SaturationPressure::CCPS);
  EXPECT_EQ(b1::choice_named<CompressorEfficiency>("max-0.8"), CompressorEfficiency::Max);
  EXPECT_EQ(b1::choice_named<CompressorEfficiency>("ccps-0.7"), CompressorEfficiency::CCPS);
  EXPECT_STREQ(b1::name_of(SaturationPressure::CCPS), "ccps");
  // B1 is the default of every choice (§2).
  EXPECT_EQ(b1::Choices{}.p_sat, SaturationPressure::NguyenWhite);
  EXPECT_EQ(b1::compressor_efficiency(b1::Choices{}.eta_cp), 0.8);
  EXPECT_EQ(b1::compressor_efficiency(CompressorEfficiency::CCPS), 0.7);
  auto message = [](auto f) {
    try {
      f();
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([] { b1::choice_named<SaturationPressure>("steam-tables"); }),
            "unknown water saturation-pressure correlation 'steam-tables'; known: 0 nguyen-white (B1), "
            "1 book-polynomial, 2 ccps");
  EXPECT_EQ(message([] { b1::choice_named<CompressorEfficiency>("map"); }),
            "unknown compressor efficiency 'map'; known: 0 max-0.8 (B1), 1 ccps-0.7");
  EXPECT_EQ(message([] { b1::choice_at<SaturationPressure>(1.0); }), "no error");
  for (double bad : {-1.0, 0.5, 3.0}) EXPECT_NE(message([&] { b1::choice_at<SaturationPressure>(bad); }), "no error");
  EXPECT_EQ(message([] { b1::choice_at<CompressorEfficiency>(2.0); }),
            "no compressor efficiency number 2; known: 0 max-0.8 (B1), 1 ccps-0.7");
  // The systems take them by name (--set fc.p_sat=ccps) and refuse unknown ones, listing the known.
  EXPECT_NO_THROW(testing::prepare("fc-steady", {{"fc.p_sat", "ccps"}, {"fc.eta_cp", "ccps-0.7"}}));
  try {
    testing::prepare("fc-steady", {{"fc.p_sat", "magnus"}});
    ADD_FAILURE() << "an unknown choice was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("known: nguyen-white, book-polynomial, ccps"), std::string::npos) << e.what();
  }
  EXPECT_THROW(testing::prepare("fc-step", {{"fc.eta_cp", "0.5"}}), UsageError);
}

TEST(FuelCell, SaturationPressureVariantsAtTheReferenceTemperatures) {
  // §1.13: the book polynomial as printed gives 42.67 / 2.81 kPa;
  // Laboratory-CCPS hard-codes 47.373 / 3.17395 kPa (exact at both by construction).
  EXPECT_NEAR(gas::p_sat_book_polynomial(353.15), 42670.0, 10.0);
  EXPECT_NEAR(gas::p_sat_book_polynomial(298.15), 2810.0, 5.0);
  EXPECT_NEAR(gas::p_sat_ccps(353.15), 47373.0, 1e-9 * 47373.0);
  EXPECT_NEAR(gas::p_sat_ccps(298.15), 3173.95, 1e-9 * 3173.95);
  for (double T = 293.15; T <= 363.15; T += 5.0)  // the two-point law stays near Nguyen-White over 20-90 C
    EXPECT_LT(relative_error(gas::p_sat_ccps(T), gas::p_sat_nguyen_white(T)), 0.02) << T;
  using C = b1::SaturationPressure;
  EXPECT_EQ(gas::p_sat(C::NguyenWhite, 353.15), gas::p_sat_nguyen_white(353.15));
  EXPECT_EQ(gas::p_sat(C::BookPolynomial, 353.15), gas::p_sat_book_polynomial(353.15));
  EXPECT_EQ(gas::p_sat(C::CCPS, 353.15), gas::p_sat_ccps(353.15));
}

// Each choice moves the B1 point (191 A, 164 V) the way its equations say:
//  - eta_cp = 0.7: the same shaft power does less compression work, so
//    the shaft settles slower with less air: erratum 3 gives about
//    lambda_O2 = 2.04 at 164 V; the delivered air leaves at the §1.3
//    temperature with eta = 0.7.
//  - a lower p_sat (book polynomial, 10 % low): the saturated cathode holds
//    p_v = p_sat, so less vapour: lower p_ca and p_sm, more air (and drier
//    ambient air), a higher lambda_O2 and p_O2, a slightly higher v_st.
//  - ccps: 0.14 % above Nguyen-White at 80 C (1.7 % below at 25 C, which only
//    sets the ambient humidity), so the point barely moves.
TEST(FuelCell, SwitchingTheUncertainItemsMovesTheB1Point) {
  using C = b1::SaturationPressure;
  using E = b1::CompressorEfficiency;
  struct Figures {
    double lambda, v_st, P_net, W_cp, p_sm, omega, p_v_ca, T_cp, p_O2;
  };
  auto at = [](b1::Choices c) {
    const auto s = steady(191.0, 164.0, c);
    for (const auto& name : fuelcell::FuelCellSystem::steady_state_names("fc."))
      EXPECT_LT(std::abs(s.der(name)), 1e-9 * std::abs(s[name])) << name;
    const Figures f{s["fc.lambda_O2"], s["fc.v_st"], s["fc.P_net"], s["fc.W_cp"], s["fc.p_sm"],
                    s["fc.omega_cp"], s["fc.ca.port.p_v"], s["fc.sm.port.T"], s["fc.ca.port.p_O2"]};
    std::printf("  p_sat %-15s eta_cp %-8s lambda_O2 %.4f  v_st %7.2f V  P_net %6.3f kW  W_cp %6.3f g/s  "
                "p_sm %.4f bar  omega %6.2f krpm  p_v,ca %6.3f kPa  T_cp %5.1f K\n",
                b1::name_of(c.p_sat), b1::name_of(c.eta_cp), f.lambda, f.v_st, f.P_net / 1e3, f.W_cp * 1e3,
                f.p_sm / 1e5, f.omega * 60 / (2 * M_PI) / 1e3, f.p_v_ca / 1e3, f.T_cp);
    return f;
  };
  const Figures base = at({});
  const Figures eta = at({C::NguyenWhite, E::CCPS});
  const Figures book = at({C::BookPolynomial, E::Max});
  const Figures ccps = at({C::CCPS, E::Max});
  const Figures both = at({C::BookPolynomial, E::CCPS});
  // The default is B1 exactly (§2).
  EXPECT_NEAR(base.lambda, 2.122, 0.005 * 2.122);
  // eta_cp = 0.7: lambda_O2 about 2.04 (§2, erratum 3; here 2.052); slower
  // shaft, less air, lower p_sm.
  EXPECT_NEAR(eta.lambda, 2.04, 0.01 * 2.04);
  EXPECT_LT(eta.omega, base.omega);
  EXPECT_LT(eta.W_cp, base.W_cp);
  EXPECT_LT(eta.p_sm, base.p_sm);
  const double head = std::pow(eta.p_sm / b1::p_atm, (b1::gamma - 1) / b1::gamma) - 1;
  EXPECT_NEAR(eta.T_cp, b1::T_atm + b1::T_atm / 0.7 * head, 1e-6 * eta.T_cp);  // §1.3 at steady state T_sm = T_cp
  // Book polynomial: the saturated cathode vapour follows p_sat (smooth cap: within 5 Pa).
  EXPECT_NEAR(book.p_v_ca, gas::p_sat_book_polynomial(b1::T_st), 5.0);
  EXPECT_NEAR(base.p_v_ca, gas::p_sat_nguyen_white(b1::T_st), 5.0);
  EXPECT_NEAR(ccps.p_v_ca, gas::p_sat_ccps(b1::T_st), 5.0);
  EXPECT_LT(book.p_sm, base.p_sm);
  EXPECT_GT(book.W_cp, base.W_cp);
  EXPECT_GT(book.lambda, base.lambda);
  EXPECT_GT(book.p_O2, base.p_O2);
  EXPECT_GT(book.v_st, base.v_st);
  EXPECT_LT(relative_error(ccps.lambda, base.lambda), 1e-3);
  EXPECT_LT(relative_error(ccps.v_st, base.v_st), 1e-3);
  // §2: the spread from the uncertain items is lambda_O2 2.04-2.15, P_net 38.5-39.6 kW.
  for (const Figures* f : {&base, &eta, &book, &ccps, &both}) {
    EXPECT_GT(f->lambda, 2.04 - 0.01);
    EXPECT_LT(f->lambda, 2.15 + 0.01);
    EXPECT_GT(f->P_net, 38.5e3 - 0.1e3);
    EXPECT_LT(f->P_net, 39.6e3 + 0.1e3);
  }
}

// T_st is one run-time parameter, fc.T_st: the parts that are isothermal at
// the stack temperature read it (they have no T of their own), so setting it
// moves them all together, and the stack voltage follows its ports.
TEST(FuelCell, StackTemperatureIsOneParameter) {
  fuelcell::FuelCellSystem fc("fc");
  EXPECT_EQ(fc.parameter("T_st").value(), b1::T_st);
  for (const char* gone : {"ca.T", "an.T", "rm.T", "cooler.T_out", "hum.T_out", "tank.T"})
    EXPECT_THROW(fc.parameter(gone), ModelError) << gone;
  EXPECT_THROW(fc.set_parameter("T_st", 80.0), ModelError);  // deg C by mistake: outside 273.15-373.15 K
  const double T = 343.15;
  const auto hot = steady(191.0, 164.0);
  const auto s = steady(191.0, 164.0, {}, {{"fc.T_st", T}});
  auto outlet_T = [&](const char* part) {  // the stream temperature WT / W a conditioner delivers
    double W = 0;
    for (const char* sp : {"W_O2", "W_N2", "W_H2", "W_v"}) W += s[std::string(part) + ".b." + sp];
    return s[std::string(part) + ".b.WT"] / W;
  };
  for (const char* port : {"fc.ca.port.T", "fc.an.port.T", "fc.rm.port.T", "fc.tank.port.T"})
    EXPECT_EQ(s[port], T) << port;
  EXPECT_NEAR(outlet_T("fc.cooler"), T, 1e-9 * T);
  EXPECT_NEAR(outlet_T("fc.hum"), T, 1e-9 * T);
  for (const auto& name : fuelcell::FuelCellSystem::steady_state_names("fc."))
    EXPECT_LT(std::abs(s.der(name)), 1e-9 * std::abs(s[name])) << name;
  // The saturated cathode holds p_sat at the new temperature (smooth cap: within 5 Pa).
  EXPECT_NEAR(s["fc.ca.port.p_v"], gas::p_sat_nguyen_white(T), 5.0);
  // The stack voltage follows the port temperature: cooler stack, lower voltage.
  EXPECT_LT(s["fc.v_st"], hot["fc.v_st"]);
  std::printf("  T_st %.2f K: v_st %.2f V (%.2f at %.2f K), lambda_O2 %.4f, p_v,ca %.0f Pa\n", T, s["fc.v_st"],
              hot["fc.v_st"], b1::T_st, s["fc.lambda_O2"], s["fc.ca.port.p_v"]);
}

// fchps run fc-steady writes one row: the steady state, with the outputs and
// the 9 states.
TEST(FuelCell, SteadyScenarioRecordsOneRow) {
  auto sc = testing::prepare("fc-steady");
  auto run = testing::simulate(std::move(sc.build.model), sc.build.options, sc.record);
  ASSERT_EQ(run.times().size(), 1u);
  EXPECT_EQ(run.times()[0], 0.0);
  for (const char* name : {"fc.lambda_O2", "fc.v_st", "fc.P_net", "fc.P_st", "fc.W_cp", "fc.p_sm", "fc.omega_cp",
                           "fc.ca.m_O2", "fc.an.m_H2", "fc.ca.m_N2", "fc.shaft.w", "fc.sm.p", "fc.sm.m", "fc.an.m_w",
                           "fc.ca.m_w", "fc.rm.p"})
    EXPECT_EQ(run.column(name).size(), 1u) << name;
  EXPECT_NEAR(run.column("fc.lambda_O2")[0], 2.122, 0.005 * 2.122);
  EXPECT_NEAR(run.column("fc.P_net")[0], 39.57e3, 0.005 * 39.57e3);
}

// The fixed-point start of the hybrid systems asks for steady states at
// several currents on one assembled model: each must be the one a freshly
// built model finds, bit for bit (nothing of a call may stay in the model),
// and the current must reach the stack.
TEST(FuelCell, SteadyStatesOnOneModelEqualFreshBuilds) {
  auto value = [](const std::vector<std::pair<std::string, double>>& values, const std::string& name) {
    for (const auto& [n, v] : values)
      if (n == name) return v;
    ADD_FAILURE() << name << " not among the steady values";
    return 0.0;
  };
  FuelCellSteadyStates steady;
  for (double I : {191.0, 120.0, 250.0}) {
    auto fresh_model = build_fc_steady(I, fuelcell::feed_forward_v_cm(I));
    Assembly fresh_assembly(*fresh_model);
    Simulation fresh(fresh_assembly, fc_options(1.0, 1.0));
    fresh.initialize();
    const auto reused = steady.at(I);
    ASSERT_FALSE(reused.empty());
    for (const auto& [name, v] : reused) EXPECT_EQ(v, fresh.y()[fresh_assembly.find(name)]) << name << " at " << I << " A";
    EXPECT_NEAR(value(reused, "fc.stack.I_st"), I, 1e-9 * I);
  }
}

TEST(FuelCell, VoltageTermsAtTheReferencePoint) {
  // §2 pressures; i = 191 A / 280 cm^2.
  const double p_sat = gas::p_sat_nguyen_white(b1::T_st);
  const fuelcell::Stack stack("stack");  // B1
  const auto v = stack.cell_voltage(b1::T_st, 20210.0, 175510.0, 211300.0, p_sat, 191.0 / 280.0);
  EXPECT_LT(relative_error(v.E, 1.1783), 0.001) << v.E;
  EXPECT_LT(relative_error(v.v_act, 0.4210), 0.002) << v.v_act;
  EXPECT_LT(relative_error(v.v_ohm, 0.1075), 0.002) << v.v_ohm;
  EXPECT_LT(relative_error(v.v_conc, 0.0106), 0.01) << v.v_conc;
  EXPECT_LT(relative_error(v.c2, 0.401), 0.005) << v.c2;  // X >= 2 branch
  EXPECT_GT(v.X, 2.0);
  // sigma_m = 0.08093 S/cm, R_ohm = 0.1575 Ohm cm^2 with lambda_m = 14 (§1.11).
  EXPECT_LT(relative_error(v.v_ohm / (191.0 / 280.0), 0.1575), 0.001);
  EXPECT_NEAR(381 * v.v_fc(), 243.57, 0.005 * 243.57);
  // The c2 blend at X = 2 is continuous (a jump would stop IDA) and exact away from it.
  const double pO2_at_X2 = (2.0 - p_sat * 1e-5) * 0.1173e5;
  auto at = [&](double pO2) { return stack.cell_voltage(b1::T_st, pO2, 175510.0, 211300.0, p_sat, 0.68).v_fc(); };
  EXPECT_LT(std::abs(at(pO2_at_X2 * (1 + 1e-9)) - at(pO2_at_X2 * (1 - 1e-9))), 1e-7);
}

TEST(FuelCell, MembraneWaterFluxByHand) {
  const double T = b1::T_st, i = 191.0 / 280.0, a_an = 0.765, a_ca = 1.0;
  const fuelcell::Stack stack("stack");  // B1
  const auto m = stack.membrane_flux(T, a_an, a_ca, i);
  auto lam = [](double a) { return 0.043 + 17.81 * a - 39.85 * a * a + 36 * a * a * a; };
  const double lm = lam(0.5 * (a_an + a_ca));  // erratum 7: lambda of the mean activity
  EXPECT_NEAR(m.lambda_m, lm, 1e-12);
  const double n_d = 0.0029 * lm * lm + 0.05 * lm;
  const double D_w = 1.25e-6 * std::exp(2416 * (1 / 303.0 - 1 / T));  // lambda_m >= 4.5
  const double N_v = n_d * i / 96485 - D_w * 0.002 / 1.1 * (lam(a_ca) - lam(a_an)) / 0.01275;
  EXPECT_NEAR(m.N_v, N_v, 1e-12 * std::abs(N_v));
  EXPECT_NEAR(lam(1.0), 14.0, 0.01);
}

TEST(FuelCell, FeedForwardLoadStepsKeepTheOxygenExcessRatioNearTwo) {
  auto run = testing::simulate(build_fc_step(), fc_options(20.0, 0.25), fc_record());
  const auto& t = run.times();
  const auto lambda = run.column("fc.lambda_O2"), v = run.column("fc.v_st"), I = run.column("fc.stack.I_st");
  const auto W = run.column("fc.W_cp"), p_rm = run.column("fc.rm.p"), P_net = run.column("fc.P_net");
  ASSERT_NEAR(t.back(), 20.0, 1e-9);
  std::vector<double> v_end, W_end;
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_GT(lambda[k], 1.5) << "t = " << t[k];  // no oxygen starvation with the feed-forward law
    EXPECT_LT(lambda[k], 2.5) << "t = " << t[k];
    const bool settled = std::fmod(t[k], 5.0) == 4.75;  // end of each 5 s level
    if (!settled) continue;
    EXPECT_NEAR(I[k], kFcStepCurrents[std::min<std::size_t>(3, static_cast<std::size_t>(t[k] / 5.0))], 1e-9);
    // §2: in B1 the feed-forward keeps lambda_O2 in 1.88-2.09 at steady state.
    EXPECT_GT(lambda[k], 1.88) << "t = " << t[k];
    EXPECT_LT(lambda[k], 2.09) << "t = " << t[k];
    EXPECT_GT(P_net[k], 0.0);
    v_end.push_back(v[k]);
    W_end.push_back(W[k]);
  }
  ASSERT_EQ(v_end.size(), 4u);
  for (int k = 1; k < 4; ++k) {
    EXPECT_LT(v_end[k], v_end[k - 1]);  // polarisation: more current, lower voltage
    EXPECT_GT(W_end[k], W_end[k - 1]);  // more air for more current
  }
  // The return-manifold throttle is subcritical at 100 A and choked at 250 A:
  // the run crosses both nozzle branches (§1.8).
  EXPECT_GT(b1::p_atm / p_rm.front(), 0.5283);
  EXPECT_LT(b1::p_atm / p_rm.back(), 0.5283);
  std::printf("  step: %zu outputs, %ld steps, %.3f s wall\n", t.size(), run.simulation->stats().steps,
              run.simulation->stats().wall_time_s);
}

// An integrator `name` at the top of the load-step system on the output of
// the fuel cell's part `part`: the time integral of a boundary flow.
void integrate_output(Component& sys, const std::string& name, const char* part, const char* output) {
  auto& root = static_cast<Composite&>(sys);
  auto& fc = static_cast<Composite&>(*root.child("fc"));
  auto& integ = root.add<control::Integrator>(name);
  root.connect(fc.child(part)->port(output), integ.u);
}

// The load-step system with integrators on the cathode's boundary flows (the
// inner flow sensors ca_in and ca_exh and the stack's O2 consumption):
// m_O2 + int(W_out + W_rct - W_in) and m_N2 + int(W_out - W_in) are linear
// invariants of the DAE, which BDF keeps to the Newton tolerance.
TEST(FuelCell, CathodeSpeciesAreConservedOverTheLoadSteps) {
  auto sys = build_fc_step();
  auto integrate = [&sys](const std::string& name, const char* part, const char* output) {
    integrate_output(*sys, name, part, output);
  };
  integrate("O2_in", "ca_in", "W_O2");
  integrate("O2_out", "ca_exh", "W_O2");
  integrate("O2_rct", "stack", "W_O2_rct");
  integrate("N2_in", "ca_in", "W_N2");
  integrate("N2_out", "ca_exh", "W_N2");
  auto o = fc_options(20.0, 0.25);
  o.rtol = 1e-9;
  auto run = testing::simulate(std::move(sys), o,
                               {"fc.ca.m_O2", "fc.ca.m_N2", "O2_in.y", "O2_out.y", "O2_rct.y", "N2_in.y", "N2_out.y"});
  const auto m_O2 = run.column("fc.ca.m_O2"), m_N2 = run.column("fc.ca.m_N2");
  const auto O2_in = run.column("O2_in.y"), O2_out = run.column("O2_out.y"), O2_rct = run.column("O2_rct.y");
  const auto N2_in = run.column("N2_in.y"), N2_out = run.column("N2_out.y");
  double worst_O2 = 0, worst_N2 = 0;
  for (std::size_t k = 0; k < m_O2.size(); ++k) {
    const double O2 = m_O2[k] + O2_out[k] + O2_rct[k] - O2_in[k], N2 = m_N2[k] + N2_out[k] - N2_in[k];
    worst_O2 = std::max(worst_O2, std::abs(O2 - m_O2[0]) / O2_in.back());
    worst_N2 = std::max(worst_N2, std::abs(N2 - m_N2[0]) / N2_in.back());
  }
  // Relative to the mass that flowed in over 20 s (0.72 kg N2, 0.22 kg O2).
  EXPECT_GT(N2_in.back(), 0.5);
  EXPECT_LE(worst_O2, 1e-8);
  EXPECT_LE(worst_N2, 1e-8);
  std::printf("  cathode balance over 20 s: O2 %.2e, N2 %.2e (relative to the throughput)\n", worst_O2, worst_N2);
}

// The anode over the load steps, with integrators on its inlet flows (the
// inner flow sensor an_in), the stack current and the membrane water flow:
//   m_H2(t) - m_H2(0) = int W_H2,in - n M_H2/(2F) int I_st          (§1.9)
//   m_w,an(t) - m_w,an(0) = int W_v,in - int W_v,membr
// are linear invariants of the DAE, which BDF keeps to the Newton tolerance.
TEST(FuelCell, AnodeHydrogenAndWaterAreConservedOverTheLoadSteps) {
  auto sys = build_fc_step();
  auto integrate = [&sys](const std::string& name, const char* part, const char* output) {
    integrate_output(*sys, name, part, output);
  };
  integrate("H2_in", "an_in", "W_H2");
  integrate("charge", "stack", "I_st");
  integrate("v_in", "an_in", "W_v");
  integrate("v_membr", "stack", "W_v_membr");
  auto o = fc_options(20.0, 0.25);
  o.rtol = 1e-9;
  auto run = testing::simulate(std::move(sys), o, {"fc.an.m_H2", "fc.an.m_w", "H2_in.y", "charge.y", "v_in.y", "v_membr.y"});
  const auto m_H2 = run.column("fc.an.m_H2"), m_w = run.column("fc.an.m_w");
  const auto H2_in = run.column("H2_in.y"), Q = run.column("charge.y");
  const auto v_in = run.column("v_in.y"), v_membr = run.column("v_membr.y");
  const double H2_per_C = b1::n_cells * gas::kMolarMass[gas::H2] / (2 * kFaradayConstant);  // [kg/C]
  double worst_H2 = 0, worst_w = 0;
  for (std::size_t k = 0; k < m_H2.size(); ++k) {
    const double H2 = m_H2[k] - m_H2[0] - (H2_in[k] - H2_per_C * Q[k]);
    const double w = m_w[k] - m_w[0] - (v_in[k] - v_membr[k]);
    worst_H2 = std::max(worst_H2, std::abs(H2) / H2_in.back());
    worst_w = std::max(worst_w, std::abs(w) / v_in.back());
  }
  // Relative to the mass that flowed in over 20 s; the anode mass itself moves
  // with the steps (p_an follows p_sm).
  EXPECT_GT(H2_in.back(), 1e-2);
  EXPECT_GT(std::abs(m_H2.back() - m_H2.front()), 1e-5);
  EXPECT_NEAR(Q.back(), 5 * (100.0 + 150.0 + 191.0 + 250.0), 1e-6 * Q.back());  // the current steps
  EXPECT_LE(worst_H2, 1e-8);
  EXPECT_LE(worst_w, 1e-8);
  std::printf("  anode balance over 20 s: H2 %.2e (in %.4f kg), water %.2e (in %.4f kg)\n", worst_H2, H2_in.back(),
              worst_w, v_in.back());
}

using testing::expect_jacobian_matches;

TEST(FuelCell, StackAndRatioJacobiansMatchFiniteDifferences) {
  fuelcell::Stack stack("x");
  fuelcell::OxygenExcessRatio ratio("x");
  for (const AtomicComponent* c : {static_cast<const AtomicComponent*>(&stack), static_cast<const AtomicComponent*>(&ratio)}) {
    SCOPED_TRACE(c->type_name());
    Assembly a = Assembly::isolated(*c);
    for (unsigned seed : {1u, 2u, 3u, 7u}) expect_jacobian_matches(a, seed);
  }
}

TEST(FuelCell, AssembledJacobiansMatchFiniteDifferences) {
  for (auto build : {+[] { return build_fc_steady(); }, +[] { return build_fc_step(); }}) {
    auto model = build();
    Assembly a(*model);
    for (unsigned seed : {11u, 12u}) expect_jacobian_matches(a, seed);
  }
}

}  // namespace
}  // namespace fchps
