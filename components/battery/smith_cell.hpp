// The Smith/Rahn/Wang 6 Ah HEV lithium-ion cell (Smith & Wang, J. Power
// Sources 161, 2006; Smith, Rahn & Wang, Energy Conv. Manag. 48, 2007), the
// parameter set of Di Domenico et al. 2010, Table 1, in SI units throughout.
//
// smith_cell() is the default: Table 1 with the four corrections of
// docs/references/battery.md §1.6:
//   1. a_s = 3 eps_s / R_s (Table 1 prints eps_e: 43 % too small, and it
//      breaks the lithium balance between solid and electrolyte);
//   2. kappa = 0.0158 c exp(-0.85 c^1.4) S/cm, c in mol/L (Table 1 drops the
//      minus sign, making kappa 5x too high);
//   3. i0 = k c_e^0.5 (c_s,max - c_se)^0.5 c_se^0.5 with the rate constants
//      k_n = 13.17, k_p = 6.784 A cm^-2 (mol cm^-3)^-1.5 (fitted to Smith's
//      i0,n = 3.6e-3, i0,p = 2.6e-3 A/cm^2 at 50 % SOC);
//   4. current-collector contact resistance R_f = 20 Ohm cm^2 (1.91 mOhm for
//      the 10452 cm^2 cell), missing from the paper.
// paper_table1() is the table as printed (no rate constant, i.e. k = 1 in
// CGS units, + sign in kappa, a_s = 3 eps_e / R_s, R_f = 0). With it the
// solid and the electrolyte exchange different amounts of lithium
// (a_s j is not 3 eps_s j / R_s): use it only to reproduce the paper.
//
// Unit conversions used below: 1 cm = 1e-2 m; 1 mol/cm^3 = 1e6 mol/m^3;
// 1 cm^2/s = 1e-4 m^2/s; 1 S/cm = 100 S/m; 1 Ohm cm^2 = 1e-4 Ohm m^2;
// k [A cm^-2 (mol cm^-3)^-1.5] x 1e4 x 1e-9 = k [A m^-2 (mol m^-3)^-1.5].
#pragma once

#include "fchps/components/physical_constants.hpp"
#include "fchps/framework/scalar.hpp"

namespace fchps::battery {

// The Smith cell's Faraday constant [C/mol]: Dualfoil's 96487, not the
// physical kFaradayConstant = 96485 (physical_constants.hpp). Part of this
// parameter set so that the cell reproduces the Dualfoil runs it is checked
// against (capacities, lithium inventories, x = 0.2158 at 3612 s;
// docs/references/battery.md §1.4). Every battery model uses it.
inline constexpr double kFaraday = 96487.0;
inline constexpr double kGas = kGasConstant;  // J/(mol K)

// One porous electrode. theta = c_s / c_s_max is the stoichiometry.
struct ElectrodeParams {
  double L;          // m, thickness
  double R_s;        // m, particle radius
  double eps_s;      // 1, active material volume fraction
  double eps_e;      // 1, electrolyte volume fraction (porosity)
  double sigma;      // S/m, solid conductivity (effective: eps_s sigma)
  double D_s;        // m^2/s, solid diffusion coefficient
  double c_s_max;    // mol/m^3, maximum solid concentration
  double k;          // A m^-2 (mol m^-3)^-1.5, exchange-current rate constant
  double theta_0;    // 1, stoichiometry at 0 % SOC
  double theta_100;  // 1, stoichiometry at 100 % SOC
};

struct CellParams {
  ElectrodeParams neg, pos;
  double L_sep;      // m, separator thickness
  double eps_e_sep;  // 1, separator porosity
  double t_plus;     // 1, transference number t+0
  double D_e;        // m^2/s, electrolyte diffusion coefficient
  double c_e0;       // mol/m^3, initial (mean) electrolyte concentration
  double alpha_a, alpha_c;  // 1, charge-transfer coefficients
  double area;       // m^2, electrode plate area A
  double R_f;        // Ohm m^2, current-collector contact resistance (R_f / A in series)
  double T;          // K, isothermal temperature
  double bruggeman;  // 1, exponent p of eps^p (kappa_eff, D_e_eff)
  double kappa_exponent_coeff;  // 1, b in kappa = 1.58 c exp(b c^1.4) S/m, c in mol/L (-0.85; the paper prints +0.85)
  bool a_s_from_eps_e;          // true: the paper's a_s = 3 eps_e / R_s; false: 3 eps_s / R_s
  double nominal_capacity_Ah;   // Ah, 1C current = nominal_capacity_Ah A
};

// Default: Table 1 with the four corrections of docs/references/battery.md §1.6.
inline CellParams smith_cell() {
  CellParams p{};
  //        L        R_s    eps_s  eps_e  sigma  D_s       c_s_max  k          theta_0 theta_100
  p.neg = {50.0e-6, 1.0e-6, 0.580, 0.332, 100.0, 2.0e-16, 16.1e3, 13.17e-5, 0.126, 0.676};
  p.pos = {36.4e-6, 1.0e-6, 0.500, 0.330, 10.0, 3.7e-16, 23.9e3, 6.784e-5, 0.936, 0.442};
  p.L_sep = 25.4e-6;
  p.eps_e_sep = 0.5;
  p.t_plus = 0.363;
  p.D_e = 2.6e-10;
  p.c_e0 = 1.2e3;
  p.alpha_a = 0.5;
  p.alpha_c = 0.5;
  p.area = 1.0452;
  p.R_f = 20.0e-4;
  p.T = 298.15;
  p.bruggeman = 1.5;
  p.kappa_exponent_coeff = -0.85;
  p.a_s_from_eps_e = false;
  p.nominal_capacity_Ah = 6.0;
  return p;
}

// Di Domenico et al. 2010, Table 1, as printed.
inline CellParams paper_table1() {
  CellParams p = smith_cell();
  p.neg.k = 1.0e-5;  // j0 without a rate constant: 1 A cm^-2 (mol cm^-3)^-1.5
  p.pos.k = 1.0e-5;
  p.kappa_exponent_coeff = +0.85;
  p.a_s_from_eps_e = true;
  p.R_f = 0.0;
  return p;
}

// Specific interfacial area a_s [1/m] of an electrode.
inline double specific_area(const ElectrodeParams& e, bool from_eps_e) {
  return 3.0 * (from_eps_e ? e.eps_e : e.eps_s) / e.R_s;
}

// Capacity [Ah] of an electrode's stoichiometry window:
// eps_s L A F c_s_max |theta_0 - theta_100|. The cathode gives 6.02 Ah, the
// anode 7.19 Ah: the windows of docs/references/battery.md §1.2 do not conserve lithium.
inline double window_capacity_Ah(const ElectrodeParams& e, double area) {
  const double d = e.theta_0 > e.theta_100 ? e.theta_0 - e.theta_100 : e.theta_100 - e.theta_0;
  return e.eps_s * e.L * area * kFaraday * e.c_s_max * d / 3600.0;
}

// exp(z) continued linearly (C1) above z = 40. Exact wherever a real cell
// goes; keeps U_p (exp(5.657 y^115)) and the Butler-Volmer exponentials
// finite, with finite derivatives, at any Newton iterate or sampled state.
template <class T>
T limited_exp(const T& z) {
  constexpr double z_max = 40.0;
  const double e_max = 2.3538526683701998541e17;  // exp(40)
  return select(z < T(z_max), exp(z), e_max * (1.0 + (z - z_max)));
}

// ---------------------------------------------------------------- OCPs
// Templated on the scalar (double, Dual, Tracer): exp/pow/sqrt unqualified so
// the fchps overloads are found. Coefficients of Smith & Wang 2006
// (docs/references/battery.md §1.1). Valid for theta in (0, 1]; U_n needs x > 0
// (the caller keeps it positive).

// Negative electrode (Li_x C6), x = theta_n. Volts vs Li/Li+.
template <class T>
T U_n(const T& x) {
  const T sqrt_x = sqrt(x);  // x^1.5 = x sqrt(x): a square root instead of a library power
  return 8.00229 + 5.0647 * x - 12.578 * sqrt_x - 8.6322e-4 / x + 2.1765e-5 * (x * sqrt_x) -
         0.46016 * exp(15.0 * (0.06 - x)) - 0.55364 * exp(-2.4326 * (x - 0.92));
}

// Positive electrode, y = theta_p. The exp(5.657 y^115) term is negligible
// below y ~ 0.95 and dives as y -> 1: it is what ends a discharge. Its
// exponent is 5.657 at y = 1; limited_exp only acts beyond y = 1.017.
template <class T>
T U_p(const T& y) {
  const T y2 = y * y, y3 = y2 * y;
  return 85.681 * y3 * y3 - 357.70 * y3 * y2 + 613.89 * y2 * y2 - 555.65 * y3 + 281.06 * y2 - 76.648 * y -
         0.30987 * limited_exp(5.657 * ipow(y, 115)) + 13.1983;
}

// Electrolyte conductivity [S/m] at c_e [mol/m^3] (bulk, before Bruggeman):
// 0.0158 c exp(b c^1.4) S/cm with c in mol/L = 1.58 c exp(b c^1.4) S/m.
// c_e must be positive (the caller regularises it).
template <class T>
T kappa(const T& c_e, double b) {
  const T c = c_e * 1e-3;  // mol/L
  return 1.58 * c * exp(b * pow(c, 1.4));
}
// The same with ln(c_e) at hand (the P2D residual needs it for the
// diffusion potential): c^1.4 = exp(1.4 (ln c_e - ln 1000)), an exponential
// instead of a library power.
template <class T>
T kappa_from_log(const T& c_e, const T& ln_c_e, double b) {
  const T c = c_e * 1e-3;  // mol/L
  return 1.58 * c * exp(b * exp(1.4 * (ln_c_e - 6.907755278982137)));
}

// Open-circuit voltage [V] at a state of charge, both electrodes placed in
// their windows at that SOC (docs/references/battery.md §1.1: 3.8922 V at 100 %,
// 3.3792 V at 0 %).
inline double ocv_at_soc(const CellParams& p, double soc) {
  const double x = p.neg.theta_0 + soc * (p.neg.theta_100 - p.neg.theta_0);
  const double y = p.pos.theta_0 + soc * (p.pos.theta_100 - p.pos.theta_0);
  return U_p(y) - U_n(x);
}

}  // namespace fchps::battery
