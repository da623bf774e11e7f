// The LQ power split of Di Domenico et al. 2010 (§2.2): the controller's
// simplified model of the converter and the battery, for LQRBlock.
//   dI_conv/dt = (-v_batt(SOC) + v_st D) / L                      (18a)
//   dSOC/dt    = I_conv / Q_max - P_load / (Q_max v_batt(SOC))    (18b), from (15), (17)
// x = (I_conv [A], SOC [1]), u = D [1], s = (P_load [W], v_st [V]).
// v_batt(SOC) is the pack's open-circuit curve from the full cell model
// (Fig. 5, battery::OcvTable); its derivative is the table's exact node
// slope, so the linearisation (22) uses dv_batt/dSOC as the paper does.
// Equilibrium (20): SOC = SOC_ref, I_conv = P_load / v_batt(SOC_ref),
// D = v_batt(SOC_ref) / v_st (the battery idle, the stack carrying the load).
#pragma once

#include <utility>

#include "fchps/components/battery/ocv_table.hpp"
#include "fchps/framework/scalar.hpp"

namespace fchps::hybrid {

struct PowerSplitModel {
  static constexpr int nx = 2, nu = 1, ns = 2;

  battery::OcvTable ocv;  // pack open-circuit voltage [V] against SOC
  double L_H = 1.0;       // converter inductance [H]
  double Q_max_C = 36e3;  // pack capacity [C] (A s)
  double soc_ref = 0.8;   // set-point of the state of charge

  // v_batt and its slope at the point of evaluation: value from the table,
  // derivative from the exact node slopes (not the segment's secant).
  template <class T> T v_batt(const T& soc) const {
    const double s0 = value_of(soc);
    return ocv.voltage(s0) + ocv.slope(s0) * (soc - s0);
  }
  template <class T> void f(const T* x, const T* u, const double* s, T* dxdt) const {
    const T v = v_batt(x[1]);
    dxdt[0] = (-v + s[1] * u[0]) / L_H;             // (18a)
    dxdt[1] = (x[0] - s[0] / v) / Q_max_C;          // (18b)
  }
  void equilibrium(const double* s, double* x_bar, double* u_bar) const {
    const double v = ocv.voltage(soc_ref);
    x_bar[0] = s[0] / v;  // (20a)
    x_bar[1] = soc_ref;
    u_bar[0] = v / s[1];  // (20b)
  }
};

}  // namespace fchps::hybrid
