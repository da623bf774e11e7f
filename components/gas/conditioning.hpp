// Static (zero-volume, zero-pressure-drop) stream conditioners of the
// cathode inlet (docs/references/fuel-cell.md §1.6): the gas state is the same at a and b, species flows
// pass through, and the outlet stream leaves at the temperature T_out.
#pragma once

#include "fchps/components/gas/gas_port.hpp"

namespace fchps::gas {

// Cooler: T_cl = T_out, humidity ratio unchanged (§1.6). It removes the heat
// c_p (a.WT + b.WT); the downstream volume sees the stream at T_out.
class Cooler : public Atomic<Cooler> {
 public:
  Cooler(std::string name, ParameterSource T_out)  // [K]
      : Atomic(std::move(name)), T_out(*this, "T_out", T_out, "K", "outlet temperature", Bounds::positive()) {}
  std::string type_name() const override { return "gas.Cooler"; }
  GasPort a{*this, "a"}, b{*this, "b"};
  template <class U> void equations(Local<U>& e) const {
    same_state(e, state, a, b);
    U W = 0.0;
    for (int i = 0; i < kSpecies; ++i) {
      e[pass[i]] = e(a.W[i]) + e(b.W[i]);
      W = W + e(b.W[i]);
    }
    e[heat] = e(b.WT) - T_out() * W;
  }

  void start(double* x, double*) const override { start_same_state(x, a, b); }
 private:
  EqArray state = equation_array("state", 5), pass = equation_array("pass", 4);
  Eq heat = equation("outlet_temperature");
 public:
  SharedParameter T_out;
};

// Humidifier (§1.6): injects water vapour so that the stream's humidity ratio
// becomes omega_des = (M_v/M_a) phi_des p_sat(T_out) / p_a,cl, where p_a,cl is
// the dry-gas partial pressure at the pressure tap (the supply manifold: the
// humidifier runs at p_sm, §1.6) and M_a the dry gas molar mass there:
//   M_a p_a,cl = sum_dry M_j p_j,tap.
//   W_v,inj = omega_des W_dry,a - W_v,a,  W_v,b = -(W_v,a + W_v,inj).
// The tap takes no flow. The injected water comes from outside the model.
class Humidifier : public Atomic<Humidifier> {
 public:
  Humidifier(std::string name, double phi_des, ParameterSource T_out, SaturationPressure p_sat_correlation)
      : Atomic(std::move(name)),
        p_sat_correlation(p_sat_correlation),
        phi_des(*this, "phi_des", phi_des, "1", "relative humidity set-point", Bounds::range(0, 1.5)),
        T_out(*this, "T_out", T_out, "K", "outlet temperature (and of p_sat)", Bounds::positive()) {}
  std::string type_name() const override { return "gas.Humidifier"; }
  GasPort a{*this, "a"}, b{*this, "b"}, tap{*this, "tap"};

  // omega_des from the tap state (kg vapour per kg dry gas).
  template <class U> U target_humidity_ratio(const Local<U>& e) const {
    U dry = 1e-9;  // [Pa kg/mol]
    for (int i = 0; i < H2O; ++i) dry = dry + kMolarMass[i] * e(tap.p[i]);
    return kMolarMass[H2O] * phi_des() * p_sat(p_sat_correlation, U(T_out())) / dry;
  }
  // The injected vapour flow W_v,inj [kg/s].
  template <class U> U injection(const Local<U>& e) const {
    return target_humidity_ratio(e) * (e(a.W[O2]) + e(a.W[N2]) + e(a.W[H2])) - e(a.W[H2O]);
  }
  template <class U> void equations(Local<U>& e) const {
    no_flow(e, tap_rows, tap);
    same_state(e, state, a, b);
    U W = 0.0;
    for (int i = 0; i < kSpecies; ++i) {
      const U source = i == H2O ? injection(e) : U(0.0);
      e[pass[i]] = e(a.W[i]) + source + e(b.W[i]);
      W = W + e(b.W[i]);
    }
    e[heat] = e(b.WT) - T_out() * W;
  }

  void start(double* x, double*) const override { start_same_state(x, a, b); }
 private:
  EqArray tap_rows = equation_array("tap", 5), state = equation_array("state", 5), pass = equation_array("pass", 4);
  Eq heat = equation("outlet_temperature");
 public:
  const SaturationPressure p_sat_correlation;
  Parameter phi_des;
  SharedParameter T_out;
};

}  // namespace fchps::gas
