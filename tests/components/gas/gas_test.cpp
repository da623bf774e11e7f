// Gas-domain components against hand computations from
// docs/references/fuel-cell.md (§1.3, §1.5-§1.9, §1.13), their AD Jacobians
// against finite differences, and exact species conservation of a small
// network over a transient. The parts are built with the fuel cell's values
// (pukrushpan2004.hpp), as FuelCellSystem builds them.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>

#include "fchps/components/control/continuous.hpp"
#include "fchps/components/fuelcell/pukrushpan2004.hpp"
#include "fchps/components/gas/boundaries.hpp"
#include "fchps/components/gas/compressor.hpp"
#include "fchps/components/gas/conditioning.hpp"
#include "fchps/components/gas/restrictions.hpp"
#include "fchps/components/gas/sensors.hpp"
#include "fchps/components/gas/volumes.hpp"
#include "fchps/framework/assembly.hpp"
#include "support.hpp"

namespace fchps {
namespace {

using namespace gas;
namespace b1 = fuelcell::pukrushpan2004;

// One component on its own: set unknowns by name, read residual rows by name.
struct Probe {
  explicit Probe(const AtomicComponent& c) : a(Assembly::isolated(c)), y(a.size()), yp(a.size()), r(a.equation_count()) {
    a.start_values(y.data(), yp.data());
  }
  void set(const std::string& name, double v) {
    const int j = a.find(name);
    if (j < 0) throw std::runtime_error("no unknown " + name);
    y[j] = v;
  }
  double get(const std::string& name) const { return y[a.find(name)]; }
  void set_state(const std::string& port, double T, const std::array<double, kSpecies>& p) {
    set(port + ".T", T);
    for (int i = 0; i < kSpecies; ++i) set(port + ".p_" + kSpeciesName[i], p[i]);
  }
  double row(const std::string& name) {
    a.residual(0.0, y.data(), yp.data(), r.data());
    for (int i = 0; i < a.equation_count(); ++i)
      if (a.equation_names()[i] == name) return r[i];
    throw std::runtime_error("no equation " + name);
  }
  // For rows "x - f(...)" with x currently 0: f = -residual.
  double explicit_value(const std::string& eq) { return -row(eq); }
  Assembly a;
  std::vector<double> y, yp, r;
};

// The parts with the values FuelCellSystem gives them (B1, pukrushpan2004.hpp):
// the gas parts have no defaults of their own.
namespace rs = b1::reference_state;
constexpr auto kNguyenWhite = SaturationPressure::NguyenWhite;
const double kAmbientVapour = b1::phi_atm * p_sat_nguyen_white(b1::T_atm) / b1::p_atm;  // y_v of ambient air (§1.6)
struct B1 {
  static std::unique_ptr<Ambient> ambient(SaturationPressure c = kNguyenWhite) {
    return std::make_unique<Ambient>("x", b1::p_atm, b1::T_atm, b1::phi_atm, b1::y_O2_atm, c);
  }
  static std::unique_ptr<MoistVolume> cathode() {
    return std::make_unique<MoistVolume>("x", std::array<bool, 3>{true, true, false}, b1::V_ca, b1::T_st,
                                         std::array<double, 4>{rs::m_O2, rs::m_N2, 0.0, rs::m_w_ca}, kNguyenWhite);
  }
  static std::unique_ptr<MoistVolume> anode() {
    return std::make_unique<MoistVolume>("x", std::array<bool, 3>{false, false, true}, b1::V_an, b1::T_st,
                                         std::array<double, 4>{0.0, 0.0, rs::m_H2, rs::m_w_an}, kNguyenWhite);
  }
  static std::unique_ptr<Nozzle> nozzle() {
    return std::make_unique<Nozzle>("x", b1::C_D_rm, b1::A_T_rm, b1::gamma, b1::R_nozzle);
  }
  static std::unique_ptr<Humidifier> humidifier() {
    return std::make_unique<Humidifier>("x", b1::phi_des, b1::T_st, kNguyenWhite);
  }
  static std::unique_ptr<ProportionalValve> valve() {
    return std::make_unique<ProportionalValve>("x", b1::K1, b1::K2, b1::phi_an_in, kNguyenWhite);
  }
  static std::unique_ptr<HydrogenTank> tank() { return std::make_unique<HydrogenTank>("x", b1::p_H2_tank, b1::T_st); }
  static std::unique_ptr<Cooler> cooler() { return std::make_unique<Cooler>("x", b1::T_st); }
  static std::unique_ptr<LinearOrifice> orifice() { return std::make_unique<LinearOrifice>("x", b1::k_ca_out); }
  static std::unique_ptr<IsothermalVolume> return_manifold() {
    return std::make_unique<IsothermalVolume>("x", b1::V_rm, b1::T_st, rs::p_rm, b1::R_a, b1::y_O2_atm, 0.0);
  }
  static std::unique_ptr<ManifoldVolume> supply_manifold() {
    return std::make_unique<ManifoldVolume>("x", b1::V_sm, rs::p_sm, rs::m_sm, b1::gamma, b1::R_a, b1::y_O2_atm,
                                            kAmbientVapour);
  }
  static std::unique_ptr<Compressor> compressor() {
    return std::make_unique<Compressor>("x", b1::compressor_constants(), b1::compressor_map, rs::omega_cp);
  }
};
template <class U>
CompressorPoint<U> b1_compressor_map(const U& w, const U& p_in, const U& T_in, const U& p_out) {
  return compressor_map(w, p_in, T_in, p_out, b1::compressor_constants(), b1::compressor_map);
}

std::array<double, kSpecies> sm_air(double p) { return humid_air(p, b1::y_O2_atm, kAmbientVapour); }
const std::array<double, kSpecies> kCathode = {20209.5, 143784.0, 0.0, 47311.2};  // §2 point [Pa]

TEST(Gas, SaturationPressureIsNguyenWhite) {
  // §1.13 / §2: 47.31 kPa at 80 C, 3.23 kPa at 25 C.
  EXPECT_NEAR(p_sat_nguyen_white(353.15), 47310.0, 10.0);
  EXPECT_NEAR(p_sat_nguyen_white(298.15), 3230.0, 5.0);
}

// A part built with a system's Parameter reads it (no parameter of its own,
// one home for the value, e.g. fc.T_st); built with a number it owns one.
// The p_sat correlation chosen at construction is the one its equations use.
TEST(Gas, PartsReadASharedParameterAndTheChosenSaturationPressure) {
  using C = b1::SaturationPressure;
  Composite sys("sys");
  Parameter T(sys, "T", 343.15, "K", "shared temperature", Bounds::positive());
  auto& v = sys.add<MoistVolume>("v", std::array<bool, 3>{true, true, false}, 0.01, T,
                                 std::array<double, 4>{1e-3, 5e-3, 0.0, 1e-3}, C::BookPolynomial);
  auto& cooler = sys.add<Cooler>("cooler", T);
  auto& own = sys.add<Cooler>("own", 330.0);
  EXPECT_TRUE(v.T.is_shared());
  EXPECT_FALSE(own.T_out.is_shared());
  EXPECT_THROW(sys.parameter("v.T"), ModelError);
  EXPECT_THROW(sys.parameter("cooler.T_out"), ModelError);
  EXPECT_EQ(sys.parameter("own.T_out").value(), 330.0);
  T.set(333.15);  // run time: every reader follows
  EXPECT_EQ(v.T(), 333.15);
  EXPECT_EQ(cooler.T_out(), 333.15);
  EXPECT_NEAR(v.vapour_capacity(), p_sat_book_polynomial(333.15) * 0.01 * kMolarMass[H2O] / (kGasConstant * 333.15),
              1e-15);
  // Boundaries and the ambient vapour follow the choice too.
  EXPECT_NEAR(B1::ambient(C::CCPS)->partial_pressures()[H2O], b1::phi_atm * 3173.95, 1e-6);
  EXPECT_NEAR(B1::ambient(C::BookPolynomial)->vapour_fraction(),
              b1::phi_atm * p_sat_book_polynomial(b1::T_atm) / b1::p_atm, 1e-15);
  EXPECT_EQ(B1::ambient()->vapour_fraction(), kAmbientVapour);
}

TEST(Gas, AmbientAirHasTheReferenceHumidityAndOxygenFraction) {
  const auto p = B1::ambient()->partial_pressures();
  const double dry = p[O2] * kMolarMass[O2] + p[N2] * kMolarMass[N2];
  EXPECT_NEAR(p[O2] + p[N2] + p[H2O], b1::p_atm, 1e-9);
  EXPECT_NEAR(kMolarMass[H2O] * p[H2O] / dry, 0.0101, 1e-4);            // omega_atm (§1.6)
  EXPECT_NEAR(kMolarMass[O2] * p[O2] / dry, 0.2330, 1e-4);              // x_O2,atm (§1.2)
  EXPECT_NEAR(dry / (p[O2] + p[N2]), 28.84e-3, 1e-6);                    // M_a,atm (§1.6)
}

TEST(Gas, LinearOrificeCarriesTheUpstreamComposition) {
  LinearOrifice o("o", b1::k_sm_out);
  Probe t(o);
  const auto up = sm_air(226596.0);
  t.set_state("a", 394.5, up);
  t.set_state("b", 353.15, kCathode);
  const double pa = 226596.0, pb = kCathode[0] + kCathode[1] + kCathode[3];
  const double W = b1::k_sm_out * (pa - pb);  // §1.5
  double total = 0, dry = 0;
  for (int i = 0; i < kSpecies; ++i) dry += kMolarMass[i] * up[i];
  for (int i = 0; i < kSpecies; ++i) {
    const double Wa = t.explicit_value("flow[" + std::to_string(i) + "]");
    const double Wb = t.explicit_value("flow[" + std::to_string(5 + i) + "]");
    EXPECT_NEAR(Wa, W * kMolarMass[i] * up[i] / dry, 1e-12 * W);
    EXPECT_DOUBLE_EQ(Wa, -Wb);  // what leaves a enters b: species conserved
    total += Wa;
  }
  EXPECT_NEAR(total, W, 1e-12 * W);
  // §1.6 (checked against the linearisation): the O2 inflow is the dry-air fraction with the ambient humidity ratio.
  EXPECT_NEAR(t.explicit_value("flow[0]"), 0.2330 / (1 + 0.0101) * W, 2e-4 * W);
  EXPECT_NEAR(t.explicit_value("flow[4]"), W * 394.5, 1e-12);  // WT = W T_upstream
  // Reverse flow carries the downstream (cathode) composition.
  t.set_state("a", 394.5, sm_air(1.5e5));
  const double Wr = b1::k_sm_out * (1.5e5 - pb);
  ASSERT_LT(Wr, 0);
  double dry_b = 0;
  for (int i = 0; i < kSpecies; ++i) dry_b += kMolarMass[i] * kCathode[i];
  EXPECT_NEAR(t.explicit_value("flow[0]"), Wr * kMolarMass[O2] * kCathode[O2] / dry_b, 1e-12 * std::abs(Wr));
  EXPECT_NEAR(t.explicit_value("flow[4]"), Wr * 353.15, 1e-12);
}

// Independent evaluation of §1.8.
double nozzle_hand(double p_up, double p_down, double T) {
  const double g = 1.4, pr = p_down / p_up, pr_c = std::pow(2 / (g + 1), g / (g - 1));
  const double s = b1::C_D_rm * b1::A_T_rm * p_up / std::sqrt(8.314 * T);
  if (pr > pr_c) return s * std::pow(pr, 1 / g) * std::sqrt(2 * g / (g - 1) * (1 - std::pow(pr, (g - 1) / g)));
  return s * std::sqrt(g) * std::pow(2 / (g + 1), (g + 1) / (2 * (g - 1)));
}

TEST(Gas, NozzleSubcriticalChokedAndContinuousAtTheCriticalRatio) {
  const double T = 353.15, g = 1.4;
  EXPECT_NEAR(std::pow(2 / (g + 1), g / (g - 1)), 0.5283, 1e-4);
  // Subcritical at the B1 return-manifold pressure (p_atm/p_rm = 0.5485).
  const double W_sub = nozzle_flow(184732.0, 101325.0, T, b1::C_D_rm, b1::A_T_rm, g, 8.314);
  EXPECT_NEAR(W_sub, nozzle_hand(184732.0, 101325.0, T), 1e-10 * W_sub);
  // Choked at 3 bar: independent of the downstream pressure.
  const double W_ch = nozzle_flow(3e5, 101325.0, T, b1::C_D_rm, b1::A_T_rm, g, 8.314);
  EXPECT_NEAR(W_ch, nozzle_hand(3e5, 101325.0, T), 1e-12 * W_ch);
  EXPECT_DOUBLE_EQ(W_ch, nozzle_flow(3e5, 0.5e5, T, b1::C_D_rm, b1::A_T_rm, g, 8.314));
  // Continuity of value and slope at pr_crit.
  const double pr_c = std::pow(2 / (g + 1), g / (g - 1)), p_up = 2.5e5, h = 1e-6 * p_up;
  auto W = [&](double pd) { return nozzle_flow(p_up, pd, T, b1::C_D_rm, b1::A_T_rm, g, 8.314); };
  const double below = W(pr_c * p_up * (1 - 1e-9)), above = W(pr_c * p_up * (1 + 1e-9));
  EXPECT_NEAR(below, above, 1e-8 * below);
  const double slope_sub = (W(pr_c * p_up + 2 * h) - W(pr_c * p_up + h)) / h;  // subcritical side
  EXPECT_LT(std::abs(slope_sub) * p_up / below, 1e-4);  // the subcritical law is flat at pr_crit
  // The component: forward and reverse, species carried from upstream.
  const auto nz = B1::nozzle();
  Probe t(*nz);
  t.set_state("a", T, {0.2 * 184732, 0.8 * 184732, 0, 0});
  t.set_state("b", b1::T_atm, B1::ambient()->partial_pressures());
  double Wc = 0;
  for (int i = 0; i < kSpecies; ++i) Wc += t.explicit_value("flow[" + std::to_string(i) + "]");
  EXPECT_NEAR(Wc, W_sub, 1e-10 * W_sub);
  t.set_state("a", T, {0.0, 0.5e5, 0, 0});  // below ambient: flow reverses
  EXPECT_LT(t.explicit_value("flow[1]"), 0.0);
}

TEST(Gas, CompressorMapReproducesTheReferencePoint) {
  // §2: omega_cp = 8446.6 rad/s, p_sm = 226596 Pa -> W_cp = 55.51 g/s, T_cp = 394.5 K.
  const double w = 8446.6, p_sm = 226596.0;
  const auto op = b1_compressor_map(w, b1::p_atm, b1::T_atm, p_sm);
  EXPECT_NEAR(op.W, 55.51e-3, 0.005 * 55.51e-3);
  const double head = std::pow(p_sm / b1::p_atm, 0.4 / 1.4) - 1;
  EXPECT_NEAR(op.T_out, b1::T_atm + b1::T_atm / 0.8 * head, 1e-9);  // §1.3
  EXPECT_NEAR(op.T_out, 394.5, 0.005 * 394.5);
  // Shaft work = enthalpy rise of the stream: tau w = C_p (T_out - T_in) W.
  EXPECT_NEAR(op.tau * w, b1::C_p * (op.T_out - b1::T_atm) * op.W, 1e-8 * op.tau * w);  // w enters as smooth_positive(w, 1)
  // At the steady reference point the motor torque (§1.4) balances tau_cp.
  const double tau_cm = b1::eta_cm * b1::k_t / b1::R_cm * (164.0 - b1::k_v * w);
  EXPECT_NEAR(op.tau, tau_cm, 0.005 * tau_cm);
  // Beyond surge (low speed, high pressure ratio) the flow is clipped at ~0, finitely.
  const auto surge = b1_compressor_map(1000.0, b1::p_atm, b1::T_atm, 3e5);
  EXPECT_GE(surge.W, 0.0);
  EXPECT_LT(surge.W, 1e-5);
  EXPECT_TRUE(std::isfinite(b1_compressor_map(0.0, b1::p_atm, b1::T_atm, 3e5).tau));
}

TEST(Gas, HumidifierReachesTheSetRelativeHumidity) {
  const auto hum = B1::humidifier();
  Probe t(*hum);
  const double p_sm = 226596.0;
  const auto sm = sm_air(p_sm);
  t.set_state("tap", 394.5, sm);
  t.set_state("a", 353.15, kCathode);
  t.set_state("b", 353.15, kCathode);
  // Inlet stream: 0.05 kg/s of supply-manifold air.
  double dry = 0;
  for (int i = 0; i < kSpecies; ++i) dry += kMolarMass[i] * sm[i];
  const double W = 0.05;
  for (int i = 0; i < kSpecies; ++i) t.set(std::string("a.W_") + kSpeciesName[i], W * kMolarMass[i] * sm[i] / dry);
  // Outlet flows (rows pass[i] = a.W + source + b.W with b.W = 0 -> b.W = -row).
  std::array<double, kSpecies> out;
  for (int i = 0; i < kSpecies; ++i) out[i] = t.row("pass[" + std::to_string(i) + "]");
  EXPECT_NEAR(out[O2], W * kMolarMass[O2] * sm[O2] / dry, 1e-15);  // dry species pass
  // §1.6 by hand: W_a,cl = W/(1+omega_atm), W_v,inj = (M_v/M_a) phi p_sat/p_a,cl W_a,cl - W_v,cl.
  const double omega_atm = kMolarMass[H2O] * sm[H2O] / (kMolarMass[O2] * sm[O2] + kMolarMass[N2] * sm[N2]);
  const double W_a = W / (1 + omega_atm), W_v = W - W_a;
  const double p_sat = p_sat_nguyen_white(353.15), p_a = p_sm - sm[H2O];
  const double W_inj = kMolarMass[H2O] / 28.84e-3 * p_sat / p_a * W_a - W_v;
  EXPECT_NEAR(out[H2O], W_v + W_inj, 2e-4 * (W_v + W_inj));
  // Outlet relative humidity at the humidifier's dry-air partial pressure: phi_des = 1.
  const double n_v = out[H2O] / kMolarMass[H2O], n_dry = out[O2] / kMolarMass[O2] + out[N2] / kMolarMass[N2];
  EXPECT_NEAR(p_a * n_v / n_dry / p_sat, 1.0, 1e-12);
  // The tap takes no flow; the outlet stream leaves at T_st.
  EXPECT_EQ(t.row("tap[0]"), t.get("tap.W_O2"));
  t.set("b.W_O2", -out[O2]);
  t.set("b.W_N2", -out[N2]);
  t.set("b.W_v", -out[H2O]);
  EXPECT_NEAR(t.explicit_value("outlet_temperature"), -353.15 * (out[O2] + out[N2] + out[H2O]), 1e-12);
}

TEST(Gas, CoolerPassesTheStreamAtItsOutletTemperature) {
  const auto c = B1::cooler();
  Probe t(*c);
  t.set("a.W_O2", 0.01);
  t.set("a.W_N2", 0.03);
  t.set("b.W_O2", -0.01);
  t.set("b.W_N2", -0.03);
  EXPECT_EQ(t.row("pass[0]"), 0.0);
  EXPECT_NEAR(t.explicit_value("outlet_temperature"), -0.04 * 353.15, 1e-14);
}

TEST(Gas, MoistVolumeCapsTheVapourAtSaturation) {
  const auto ca = B1::cathode();  // V = 0.01 m3, T = 353.15 K
  const double cap = ca->vapour_capacity();
  EXPECT_NEAR(cap, 2.904e-3, 0.002 * 2.904e-3);  // p_sat V M_v/(R T); §1.14
  Probe t(*ca);
  t.set("m_O2", 2.2026e-3);
  t.set("m_N2", 13.712e-3);
  t.set_state("port", 0.0, {0.0, 0.0, 0.0, 0.0});  // rows state[k] = port value - f(masses)
  auto p_of = [&](const char* s) { return -t.row(std::string("state[") + s + "]"); };
  t.set("m_w", 2 * cap);  // liquid present: vapour at saturation
  // smooth cap of width delta = 1e-2 cap: bias delta^2/(4 |m_w - cap|) = 2.5e-5 cap here
  EXPECT_NEAR(p_of("4"), p_sat_nguyen_white(353.15), 3e-5 * p_sat_nguyen_white(353.15));
  EXPECT_LT(p_of("4"), p_sat_nguyen_white(353.15));  // never above saturation
  t.set("m_w", 0.5 * cap);  // unsaturated
  EXPECT_NEAR(p_of("4"), 0.5 * p_sat_nguyen_white(353.15), 6e-5 * p_sat_nguyen_white(353.15));  // bias 5e-5
  EXPECT_NEAR(p_of("1"), 2.2026e-3 * 8.314 * 353.15 / (32e-3 * 0.01), 1e-9);  // p_O2 (§1.7)
  EXPECT_NEAR(p_of("1"), 20209.5, 0.5);                                     // §2 point
  EXPECT_EQ(p_of("3"), 0.0);                                                // no H2 held
}

TEST(Gas, ValveDeliversHumidifiedHydrogenProportionalToThePressureError) {
  const auto v = B1::valve();
  Probe t(*v);
  t.set_state("a", b1::T_st, {0, 0, B1::tank()->p(), 0});
  const double p_an = 211706.0, p_sm = 226596.0, p_sat = p_sat_nguyen_white(b1::T_st);
  t.set_state("b", b1::T_st, {0, 0, p_an - 36194.0, 36194.0});
  t.set("p_ref", p_sm);
  const double W = b1::K1 * (b1::K2 * p_sm - p_an);  // §1.9
  const double omega = kMolarMass[H2O] / kMolarMass[H2] * p_sat / (p_an - p_sat);
  EXPECT_NEAR(t.explicit_value("flow[2]"), W / (1 + omega), 1e-10 * W);
  EXPECT_NEAR(t.explicit_value("flow[3]"), W * omega / (1 + omega), 1e-10 * W);
  EXPECT_NEAR(t.explicit_value("flow[7]"), -W / (1 + omega), 1e-10 * W);
  // Reverse (anode above K2 p_ref): the anode gas flows back.
  t.set("p_ref", 1e5);
  EXPECT_LT(t.explicit_value("flow[2]"), 0.0);
  EXPECT_LT(t.explicit_value("flow[3]"), 0.0);
}

using testing::expect_jacobian_matches;

TEST(Gas, ADJacobiansMatchFiniteDifferencesAndThePatternIsComplete) {
  std::vector<std::unique_ptr<AtomicComponent>> parts;
  parts.push_back(B1::ambient());
  parts.push_back(B1::tank());
  parts.push_back(B1::return_manifold());
  parts.push_back(B1::supply_manifold());
  parts.push_back(B1::cathode());
  parts.push_back(B1::anode());
  parts.push_back(B1::orifice());
  parts.push_back(B1::nozzle());
  parts.push_back(B1::valve());
  parts.push_back(B1::cooler());
  parts.push_back(B1::humidifier());
  parts.push_back(B1::compressor());
  parts.push_back(std::make_unique<PressureSensor>("x"));
  parts.push_back(std::make_unique<MassFlowSensor>("x"));
  for (const auto& c : parts) {
    SCOPED_TRACE(c->type_name());
    Assembly a = Assembly::isolated(*c);
    for (unsigned seed : {1u, 2u, 3u, 5u, 7u}) expect_jacobian_matches(a, seed);
  }
}

// Two moist volumes between a 3 bar reservoir and ambient, with integrators
// on the boundary flows: the mass of every species in the volumes plus what
// left minus what entered is constant, a linear invariant that BDF keeps to
// the Newton tolerance.
std::unique_ptr<Component> build_two_volumes() {
  auto sys = std::make_unique<Composite>("tv");
  auto& src = sys->add<Ambient>("src", 3e5, 330.0, 0.3, b1::y_O2_atm, kNguyenWhite);
  auto& v1 = sys->add<MoistVolume>("v1", std::array<bool, 3>{true, true, false}, 0.01, 353.15,
                                   std::array<double, 4>{1e-3, 5e-3, 0.0, 0.2e-3}, kNguyenWhite);
  auto& v2 = sys->add<MoistVolume>("v2", std::array<bool, 3>{true, true, false}, 0.005, 353.15,
                                   std::array<double, 4>{0.2e-3, 6e-3, 0.0, 1.0e-3}, kNguyenWhite);
  auto& sink = sys->add<Ambient>("sink", b1::p_atm, b1::T_atm, b1::phi_atm, b1::y_O2_atm, kNguyenWhite);
  auto& in = sys->add<MassFlowSensor>("in");
  auto& out = sys->add<MassFlowSensor>("out");
  auto& o1 = sys->add<LinearOrifice>("o1", 2e-7);
  auto& o2 = sys->add<LinearOrifice>("o2", 1e-7);
  auto& nz = sys->add<Nozzle>("nz", b1::C_D_rm, b1::A_T_rm, b1::gamma, b1::R_nozzle);
  sys->connect(src.port, in.a);
  sys->connect(in.b, o1.a);
  sys->connect(o1.b, v1.port);
  sys->connect(v1.port, o2.a);
  sys->connect(o2.b, v2.port);
  sys->connect(v2.port, nz.a);
  sys->connect(nz.b, out.a);
  sys->connect(out.b, sink.port);
  for (const char* s : {"W_O2", "W_N2", "W_v"}) {
    auto& i_in = sys->add<control::Integrator>(std::string("in_") + s);
    auto& i_out = sys->add<control::Integrator>(std::string("out_") + s);
    sys->connect(in.port(s), i_in.u);
    sys->connect(out.port(s), i_out.u);
  }
  return sys;
}

TEST(Gas, SpeciesAreConservedOverATransient) {
  SolverOptions o;
  o.t_end = 2.0;
  o.output_interval = 0.1;
  o.rtol = 1e-9;
  o.atol = 1e-10;
  auto run = testing::simulate(build_two_volumes(), o,
                               {"v1.m_O2", "v1.m_N2", "v1.m_w", "v2.m_O2", "v2.m_N2", "v2.m_w", "in_W_O2.y", "out_W_O2.y",
                                "in_W_N2.y", "out_W_N2.y", "in_W_v.y", "out_W_v.y"});
  for (const char* s : {"O2", "N2", "v"}) {
    SCOPED_TRACE(s);
    const std::string m = std::string("m_") + (s[0] == 'v' ? "w" : s);
    const auto m1 = run.column("v1." + m), m2 = run.column("v2." + m);
    const auto in = run.column(std::string("in_W_") + s + ".y"), out = run.column(std::string("out_W_") + s + ".y");
    const double budget0 = m1[0] + m2[0] - in[0] + out[0];
    double moved = 0;
    for (std::size_t k = 0; k < m1.size(); ++k) {
      const double budget = m1[k] + m2[k] - in[k] + out[k];
      EXPECT_LE(std::abs(budget - budget0), 1e-8 * budget0) << "t = " << run.times()[k];
      moved = std::max(moved, std::abs(m1[k] - m1[0]) + std::abs(in[k]));
    }
    EXPECT_GT(moved, 0.05 * budget0);  // a real transient, not a still state
  }
}

}  // namespace
}  // namespace fchps
