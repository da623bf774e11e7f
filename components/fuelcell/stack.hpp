// The PEM stack (membrane electrode assemblies of n cells in series) between
// the lumped cathode and anode volumes (docs/references/fuel-cell.md §1.7,
// §1.9-§1.11; the § below are its sections).
// Electrically: pins p (+) and n (-), v_st = p.v - n.v = n v_fc(I_st), where
// I_st = n.i is the current the stack delivers (out of p, back into n).
// Gas side: its flows at the cathode and anode ports are the reactions and
// the membrane water transport, so the volumes' species balances of §1.7 and
// §1.9 come out of the connection "sum = 0" rows:
//   cathode: O2 consumed W_O2,rct = n M_O2 I/(4F); vapour in W_v,gen + W_v,membr
//   anode:   H2 consumed W_H2,rct = n M_H2 I/(2F); vapour out W_v,membr
#pragma once

#include "fchps/components/electrical/one_port.hpp"
#include "fchps/components/fuelcell/pukrushpan2004.hpp"
#include "fchps/components/gas/gas_port.hpp"
#include "fchps/components/physical_constants.hpp"

namespace fchps::fuelcell {

namespace b1 = pukrushpan2004;
using gas::kMolarMass;
using gas::smooth_positive;

// ---------------------------------------------------------------- §1.10 membrane
// Water content of the membrane at water activity a.
template <class U> U membrane_water_content(const U& a) {
  const U cubic = 0.043 + 17.81 * a - 39.85 * a * a + 36.0 * a * a * a;  // 0 < a <= 1
  const U linear = 14.0 + 1.4 * (a - 1.0);                                // 1 < a <= 3
  return select(value_of(a) <= 1.0, cubic, linear);
}

template <class U> struct MembraneFlux {
  U lambda_m;  // membrane water content at the mean activity
  U n_d;       // electro-osmotic drag coefficient
  U D_w;       // water diffusion coefficient [cm^2/s]
  U N_v;       // net water flux anode -> cathode [mol/(s cm^2)]
};

// ---------------------------------------------------------------- §1.11 voltage
template <class U> struct CellVoltage {
  U E, v_act, v_ohm, v_conc, c2, X;
  U v_fc() const { return E - v_act - v_ohm - v_conc; }
};

class Stack : public electrical::OnePort<Stack> {
 public:
  explicit Stack(std::string name, double n_cells = b1::n_cells, double A_fc_cm2 = b1::A_fc_cm2,
                 b1::SaturationPressure p_sat_correlation = b1::Choices{}.p_sat)
      : OnePort(std::move(name)),
        p_sat_correlation(p_sat_correlation),
        n_cells(*this, "n_cells", n_cells, "1", "cells in series", Bounds::positive()),
        A_fc(*this, "A_fc", A_fc_cm2, "cm2", "active area", Bounds::positive()),
        t_m(*this, "t_m", b1::t_m_cm, "cm", "membrane thickness", Bounds::positive()),
        rho_m(*this, "rho_m", b1::rho_m_dry, "kg/cm3", "membrane dry density", Bounds::positive()),
        M_m(*this, "M_m", b1::M_m_dry, "kg/mol", "membrane dry equivalent weight", Bounds::positive()),
        lambda_v(*this, "lambda_v", b1::lambda_m_voltage, "1", "membrane water content in sigma_m", Bounds::positive()),
        i_max(*this, "i_max", b1::i_max, "A/cm2", "limiting current density", Bounds::positive()),
        c1(*this, "c1", b1::c1, "cm2/A", "activation-loss exponent", Bounds::positive()),
        c3(*this, "c3", b1::c3, "1", "concentration-loss exponent", Bounds::positive()),
        b11(*this, "b11", b1::b11, "S/cm", "membrane conductivity slope"),
        b12(*this, "b12", b1::b12, "S/cm", "membrane conductivity offset"),
        b2(*this, "b2", b1::b2, "K", "membrane conductivity activation", Bounds::positive()) {}
  std::string type_name() const override { return "fuelcell.Stack"; }
  gas::GasPort cathode{*this, "cathode"}, anode{*this, "anode"};
  RealOutput I_st{*this, "I_st", {.unit = "A", .nominal = 100.0}};
  // A stack delivers power: a negative stack voltage is a current density
  // past the polarisation curve's limit (i_max), outside the model.
  RealOutput v_st{*this, "v_st", {.unit = "V", .nominal = 100.0, .min = 0.0}};
  RealOutput P_st{*this, "P_st", {.unit = "W", .nominal = 1e4}};
  RealOutput W_O2_rct{*this, "W_O2_rct", {.unit = "kg/s", .nominal = 1e-3}};
  RealOutput W_v_membr{*this, "W_v_membr", {.unit = "kg/s", .nominal = 1e-3}};  // anode -> cathode (water balances)

  // The membrane (§1.10) and the cell voltage (§1.11) with this stack's
  // parameters, which are their one home.
  // N_v = n_d i/F - D_w (c_v,ca - c_v,an)/t_m, i in A/cm^2, with
  // lambda_m = lambda((a_an + a_ca)/2) (erratum 7). D_lambda is piecewise as
  // printed; it is continuous at 2 and 3 (selects) but jumps at
  // lambda_m = 4.5 (0.495e-6 -> 1.25e-6), a dry-membrane region; that jump is
  // blended with a tanh step of width D_switch_width (exact to 1e-16 at the B1
  // point, lambda_m = 9.4). A jump would stop IDA (it drives the water states).
  template <class U>
  MembraneFlux<U> membrane_flux(const U& T_fc, const U& a_an, const U& a_ca, const U& i) const {
    const U lambda_m = membrane_water_content(0.5 * (a_an + a_ca));
    const U n_d = 0.0029 * lambda_m * lambda_m + 0.05 * lambda_m - 3.4e-19;
    const double l = value_of(lambda_m);
    const U ramp_up = 1e-6 * (1.0 + 2.0 * (lambda_m - 2.0));
    const U ramp_down = 1e-6 * (3.0 - 1.67 * (lambda_m - 3.0));
    const U below = select(l < 2.0, U(1e-6) + 0.0 * lambda_m, select(l <= 3.0, ramp_up, ramp_down));
    const U D_lambda = below + (1.25e-6 - below) * gas::smooth_step(lambda_m, 4.5, D_switch_width);
    const U D_w = D_lambda * exp(2416.0 * (1.0 / 303.0 - 1.0 / T_fc));
    const U c_an = rho_m() * membrane_water_content(a_an) / M_m();  // [mol/cm^3]
    const U c_ca = rho_m() * membrane_water_content(a_ca) / M_m();
    const U N_v = n_d * i / kFaradayConstant - D_w * (c_ca - c_an) / t_m();
    return {lambda_m, n_d, D_w, N_v};
  }

  // Cell voltage, pressures in Pa (converted to bar as the fits require).
  // Logs take smooth_positive(., 1 Pa) so that no argument reaches 0.
  template <class U>
  CellVoltage<U> cell_voltage(const U& T_fc, const U& p_O2_Pa, const U& p_H2_Pa, const U& p_ca_Pa, const U& p_sat_Pa,
                              const U& i) const {
    const U p_O2 = smooth_positive(p_O2_Pa, 1.0) * 1e-5, p_H2 = smooth_positive(p_H2_Pa, 1.0) * 1e-5;
    const U p_dry = smooth_positive(p_ca_Pa - p_sat_Pa, 1.0) * 1e-5;  // p_ca - p_sat [bar]
    const U p_sat = p_sat_Pa * 1e-5;
    const double atm = 1.01325;  // [bar]
    const U E = 1.229 - 0.85e-3 * (T_fc - 298.15) + 4.3085e-5 * T_fc * (log(p_H2 / atm) + 0.5 * log(p_O2 / atm));
    const U v0 = 0.279 - 8.5e-4 * (T_fc - 298.15) +
                 4.3085e-5 * T_fc * (log(p_dry / atm) + 0.5 * log(0.1173 * p_dry / atm));
    const U X = p_O2 / 0.1173 + p_sat;
    const U va = (-1.618e-5 * T_fc + 1.618e-2) * X * X + (1.8e-4 * T_fc - 0.166) * X + (-5.8e-4 * T_fc + 0.5736);
    const U v_act = v0 + va * (1.0 - exp(-c1() * i));
    const U sigma_m = (b11() * lambda_v() - b12()) * exp(b2() * (1.0 / 303.0 - 1.0 / T_fc));  // [S/cm]
    const U v_ohm = i * t_m() / sigma_m;
    // c2 is discontinuous at X = 2 (0.430 vs 0.409 at 353 K, erratum 8). A jump
    // in v_st would stop IDA (v_st is algebraic and in the error test), so the
    // two fits are blended with a tanh step of width 0.002 (X in bar + atm
    // units as printed): exact to 1e-16 at |X - 2| > 0.04 (B1: X = 2.196).
    const U c2_low = (7.16e-4 * T_fc - 0.622) * X + (-1.45e-3 * T_fc + 1.68);
    const U c2_high = (8.66e-5 * T_fc - 0.068) * X + (-1.6e-4 * T_fc + 0.54);
    const U c2 = c2_low + (c2_high - c2_low) * gas::smooth_step(X, 2.0, c2_switch_width);
    const U v_conc = i * pow(smooth_positive(c2 * i / i_max(), 1e-6), c3());
    return {E, v_act, v_ohm, v_conc, c2, X};
  }

  template <class U> void equations(Local<U>& e) const {
    using namespace gas;
    const U I = e(n.i);         // delivered current [A]
    const U i = I / A_fc();     // current density [A/cm^2]
    const U T_fc = e(cathode.T);
    const U p_sat_ca = p_sat(p_sat_correlation, T_fc), p_sat_an = p_sat(p_sat_correlation, e(anode.T));
    const U p_ca = total_pressure(e, cathode);
    const auto v = cell_voltage(T_fc, e(cathode.p[O2]), e(anode.p[H2]), p_ca, p_sat_ca, i);
    const auto m = membrane_flux(T_fc, e(anode.p[H2O]) / p_sat_an, e(cathode.p[H2O]) / p_sat_ca, i);
    const U W_membr = m.N_v * kMolarMass[H2O] * A_fc() * n_cells();  // [kg/s] anode -> cathode
    const double per_I = n_cells() / kFaradayConstant;
    const U W_O2 = kMolarMass[O2] * per_I / 4.0 * I, W_H2 = kMolarMass[H2] * per_I / 2.0 * I;
    const U W_gen = kMolarMass[H2O] * per_I / 2.0 * I;
    const U v_stack = n_cells() * v.v_fc();

    e[voltage] = across(e) - v_stack;
    const U ca_in[kSpecies] = {W_O2, U(0.0), U(0.0), -(W_gen + W_membr)};  // into the stack
    const U an_in[kSpecies] = {U(0.0), U(0.0), W_H2, W_membr};
    for (int s = 0; s < kSpecies; ++s) {
      e[ca_rows[s]] = e(cathode.W[s]) - ca_in[s];
      e[an_rows[s]] = e(anode.W[s]) - an_in[s];
    }
    e[ca_rows[kSpecies]] = e(cathode.WT);  // isothermal stack: no enthalpy accounting
    e[an_rows[kSpecies]] = e(anode.WT);
    e[out_I] = e(I_st.y) - I;
    e[out_v] = e(v_st.y) - v_stack;
    e[out_P] = e(P_st.y) - v_stack * I;
    e[out_W] = e(W_O2_rct.y) - W_O2;
    e[out_membr] = e(W_v_membr.y) - W_membr;
  }

  void start(double* x, double*) const override {
    std::vector<std::pair<Eq, Var>> rows = {
        {out_I, I_st.y}, {out_v, v_st.y}, {out_P, P_st.y}, {out_W, W_O2_rct.y}, {out_membr, W_v_membr.y}};
    for (int s = 0; s <= gas::kSpecies; ++s) {
      rows.push_back({ca_rows[s], s < gas::kSpecies ? cathode.W[s] : cathode.WT});
      rows.push_back({an_rows[s], s < gas::kSpecies ? anode.W[s] : anode.WT});
    }
    gas::start_explicit(*this, x, rows);
  }
 private:
  Eq voltage = equation("voltage");
  EqArray ca_rows = equation_array("cathode_flow", 5), an_rows = equation_array("anode_flow", 5);
  Eq out_I = equation("out_I_st"), out_v = equation("out_v_st"), out_P = equation("out_P_st"),
     out_W = equation("out_W_O2_rct"), out_membr = equation("out_W_v_membr");
 public:
  const b1::SaturationPressure p_sat_correlation;  // of the water activities and the voltage
  Parameter n_cells, A_fc, t_m, rho_m, M_m, lambda_v, i_max, c1, c3, b11, b12, b2;
  // Widths of the blends that replace two jumps of the printed fits (numerics, not physics).
  static constexpr double c2_switch_width = 0.002;  // c2 at X = 2
  static constexpr double D_switch_width = 0.02;    // D_lambda at lambda_m = 4.5
};

}  // namespace fchps::fuelcell
