// Lumped gas volumes: they own the across variables of their one port (any
// number of flow elements connect to it; their flows add up at the port).
// § are sections of docs/references/fuel-cell.md.
//  - IsothermalVolume: total pressure state, fixed composition (return manifold, §1.8)
//  - ManifoldVolume:   mass and pressure states with the energy balance (supply manifold, §1.5)
//  - MoistVolume:      species masses, water capped at saturation (cathode §1.7, anode §1.9)
#pragma once

#include <memory>

#include "fchps/components/gas/gas_port.hpp"

namespace fchps::gas {

// dp/dt = (R T / V) sum_i W_i (§1.8), T constant; the composition (dry O2
// mole fraction y_O2_dry, vapour mole fraction y_v) is a fixed parameter,
// as the 9-state model tracks no species in this volume. Species are
// therefore conserved exactly only while the outflow composition is not
// needed downstream (it leaves to ambient).
class IsothermalVolume : public Atomic<IsothermalVolume> {
 public:
  // V [m^3], T [K], p0 [Pa], R_gas [J/(kg K)], mole fractions y_O2_dry and y_v.
  IsothermalVolume(std::string name, double V, ParameterSource T, double p0, double R_gas, double y_O2_dry,
                   double y_v)
      : Atomic(std::move(name)),
        V(*this, "V", V, "m3", "volume", Bounds::positive()),
        T(*this, "T", T, "K", "temperature (isothermal)", Bounds::positive()),
        R_gas(*this, "R_gas", R_gas, "J/(kg.K)", "specific gas constant of the mixture", Bounds::positive()),
        y_O2_dry(*this, "y_O2_dry", y_O2_dry, "1", "O2 mole fraction of the dry gas", Bounds::range(0, 1)),
        y_v(*this, "y_v", y_v, "1", "vapour mole fraction", Bounds::range(0, 1)),
        p_start(*this, "p_start", p0, "Pa", "initial pressure", Bounds::positive()) {}
  std::string type_name() const override { return "gas.IsothermalVolume"; }
  GasPort port{*this, "port"};
  // Physical ranges (checked at outputs, VarOptions::min): a pressure below
  // zero means the volume was emptied by more than it held.
  Var p = variable("p", {.unit = "Pa", .nominal = 1e5, .min = 0.0, .description = "total pressure"});

  template <class U> void equations(Local<U>& e) const {
    set_state(e, state, port, U(T()), humid_air(e(p), y_O2_dry(), y_v()));
    U W = 0.0;
    for (int i = 0; i < kSpecies; ++i) W = W + e(port.W[i]);
    e[mass] = V() / (R_gas() * T()) * e.der(p) - W;
  }
  void start(double* x, double*) const override {
    x[p.index] = p_start();
    start_state(x, port, T(), humid_air(p_start(), y_O2_dry(), y_v()));
  }

 private:
  EqArray state = equation_array("state", 5);
  Eq mass = equation("mass");
 public:
  Parameter V;
  SharedParameter T;
  Parameter R_gas, y_O2_dry, y_v, p_start;
};

// Filling/emptying with the energy balance (§1.5):
//   dm/dt = sum_i W_i,  dp/dt = (gamma R_a / V) WT,  T = p V/(R_a m),
// where WT = W_in T_in - W_out T is the port's temperature-weighted flow.
// Fixed composition: the air it receives (dry O2 mole fraction y_O2_dry,
// vapour mole fraction y_v; ambient air's is Ambient::vapour_fraction()).
class ManifoldVolume : public Atomic<ManifoldVolume> {
 public:
  // V [m^3], p0 [Pa], m0 [kg], gamma [1], R_gas [J/(kg K)], mole fractions y_O2_dry and y_v.
  ManifoldVolume(std::string name, double V, double p0, double m0, double gamma, double R_gas, double y_O2_dry,
                 double y_v)
      : Atomic(std::move(name)),
        V(*this, "V", V, "m3", "volume", Bounds::positive()),
        gamma(*this, "gamma", gamma, "1", "ratio of specific heats", {1.0, 2.0, true}),
        R_gas(*this, "R_gas", R_gas, "J/(kg.K)", "air gas constant", Bounds::positive()),
        y_O2_dry(*this, "y_O2_dry", y_O2_dry, "1", "O2 mole fraction of the dry air", Bounds::range(0, 1)),
        y_v(*this, "y_v", y_v, "1", "vapour mole fraction", Bounds::range(0, 1)),
        p_start(*this, "p_start", p0, "Pa", "initial pressure", Bounds::positive()),
        m_start(*this, "m_start", m0, "kg", "initial air mass", Bounds::positive()) {}
  std::string type_name() const override { return "gas.ManifoldVolume"; }
  GasPort port{*this, "port"};
  Var p = variable("p", {.unit = "Pa", .nominal = 1e5, .min = 0.0, .description = "pressure"});
  Var m = variable("m", {.unit = "kg", .nominal = 1e-2, .min = 0.0, .description = "gas mass"});

  template <class U> void equations(Local<U>& e) const {
    const U temperature = e(p) * V() / (R_gas() * e(m));
    set_state(e, state, port, temperature, humid_air(e(p), y_O2_dry(), y_v()));
    U W = 0.0;
    for (int i = 0; i < kSpecies; ++i) W = W + e(port.W[i]);
    e[mass] = e.der(m) - W;
    e[energy] = e.der(p) - gamma() * R_gas() / V() * e(port.WT);
  }
  void start(double* x, double*) const override {
    x[p.index] = p_start();
    x[m.index] = m_start();
    start_state(x, port, p_start() * V() / (R_gas() * m_start()), humid_air(p_start(), y_O2_dry(), y_v()));
  }

 private:
  EqArray state = equation_array("state", 5);
  Eq mass = equation("mass"), energy = equation("energy");
 public:
  Parameter V, gamma, R_gas, y_O2_dry, y_v, p_start, m_start;
};

// An isothermal volume holding masses of some of O2, N2, H2 and always water
// (vapour + liquid, §1.7 and §1.9):
//   dm_i/dt = W_i (port),  dm_w/dt = W_v (liquid never leaves, §1.7)
//   p_i = m_i R T/(M_i V);  m_v = min(m_w, m_v,max),  m_v,max = p_sat(T) V M_v/(R T)
// The min is a smooth min (gas::smooth_min) of width delta_rel m_v,max
// (default 1e-2): no kink for the Jacobian, and wide enough that finite
// differences agree with AD near the cap. Its bias is delta^2/(4 |m_w - m_v,max|):
// 1.5e-7 kg (1.4e-4 of m_v) in the anode, 3 Pa of p_v in the cathode of the
// fuel cell's reference point (§2).
// Species the volume does not hold have zero partial pressure; their port
// flow is ignored (nothing upstream carries them in the intended wiring).
class MoistVolume : public Atomic<MoistVolume> {
 public:
  // holds: O2, N2, H2; V [m^3]; T [K]; m0: initial masses of O2, N2, H2 and water [kg].
  MoistVolume(std::string name, std::array<bool, 3> holds, double V, ParameterSource T, std::array<double, 4> m0,
              SaturationPressure p_sat_correlation)
      : Atomic(std::move(name)),
        p_sat_correlation(p_sat_correlation),
        V(*this, "V", V, "m3", "volume", Bounds::positive()),
        T(*this, "T", T, "K", "temperature (isothermal)", Bounds::positive()),
        delta_rel(*this, "delta_rel", 1e-2, "1", "width of the smooth vapour cap / m_v,max", Bounds::positive()) {
    for (int i = 0; i < kSpecies; ++i) {
      if (i < 3 && !holds[i]) continue;
      const std::string s = i == H2O ? "w" : kSpeciesName[i];
      // A mass below zero: more of the species left than the volume held (a
      // load beyond what the supply delivers); the run fails naming it.
      m[i] = variable("m_" + s, {.unit = "kg", .nominal = 1e-3, .min = 0.0, .description = "mass of " + s});
      balance[i] = equation("balance_" + s);
      m_start[i] = std::make_unique<Parameter>(*this, "m_" + s + "_start", m0[i], "kg", "initial mass",
                                               Bounds::non_negative());
    }
  }
  std::string type_name() const override { return "gas.MoistVolume"; }
  GasPort port{*this, "port"};
  std::array<Var, kSpecies> m;  // index -1 for species not held; m[H2O] = total water

  double vapour_capacity() const {  // m_v,max [kg]
    return p_sat(p_sat_correlation, T()) * V() * kMolarMass[H2O] / (kGasConstant * T());
  }
  template <class U> std::array<U, kSpecies> partial_pressures(const Local<U>& e) const {
    std::array<U, kSpecies> p;
    const double RT_V = kGasConstant * T() / V();
    for (int i = 0; i < H2O; ++i) p[i] = m[i].index >= 0 ? e(m[i]) * (RT_V / kMolarMass[i]) : U(0.0);
    const double cap = vapour_capacity();
    p[H2O] = smooth_min(e(m[H2O]), U(cap), delta_rel() * cap) * (RT_V / kMolarMass[H2O]);
    return p;
  }
  template <class U> void equations(Local<U>& e) const {
    set_state(e, state, port, U(T()), partial_pressures(e));
    for (int i = 0; i < kSpecies; ++i)
      if (m[i].index >= 0) e[balance[i]] = e.der(m[i]) - e(port.W[i]);
  }
  void start(double* x, double*) const override {
    std::array<double, kSpecies> p{};
    for (int i = 0; i < kSpecies; ++i)
      if (m[i].index >= 0) x[m[i].index] = (*m_start[i])();
    std::vector<double> xp(x, x + variable_count());  // start(): not on the hot path
    Local<double> e(0.0, x, xp.data(), nullptr, nullptr);
    p = partial_pressures(e);
    start_state(x, port, T(), p);
  }

 private:
  EqArray state = equation_array("state", 5);
  std::array<Eq, kSpecies> balance;

 public:
  const SaturationPressure p_sat_correlation;  // of the vapour cap
  Parameter V;
  SharedParameter T;
  Parameter delta_rel;
  std::array<std::unique_ptr<Parameter>, kSpecies> m_start;
};

}  // namespace fchps::gas
