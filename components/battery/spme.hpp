// Single-particle model with electrolyte (SPMe) of the Smith cell, for the
// EKF: SpmWithAnodeLag (the cathode particle on Nr radial nodes and the
// anode surface lag, spm.hpp) plus the electrolyte concentration on
// N_n / N_s / N_p finite volumes in x, after Marquis, Sulzer, Timms, Please
// and Chapman, "An asymptotic derivation of a single particle model with
// electrolyte", J. Electrochem. Soc. 166 (2019) A3693, and Moura, Argomedo,
// Klein, Mirtabatabaei and Krstic, "Battery state estimation for a single
// particle model with electrolyte dynamics", IEEE TCST 25 (2017) 453.
//
// States, in this order: theta_p at the Nr cathode nodes, the anode lag z
// (spm.hpp), then u_k = c_e,k / c_e0 in the N_n + N_s + N_p cells from
// x = 0. The SPM's uniform reaction (each electrode's pore-wall flux is its
// mean, j = +-I / (F a_s L A)) makes the electrolyte equation of the P2D
// (eq. 3 of Di Domenico et al. 2010) linear:
//   eps_e du/dt = d/dx (eps_e^brug D_e du/dx) + (1 - t+) I / (F A L c_e0)   (anode, production)
//                                               - (1 - t+) I / (F A L c_e0)   (cathode)
//   no flux at x = 0 and x = L,
// in the P2D cell's conservative form (each face flux once, harmonic face
// coefficients), so sum eps_e dx u is constant to round-off.
// The voltage is the SPM's with the electrolyte's two effects (Marquis et
// al., eq. for V in the SPMe):
//   * the exchange currents see each electrode's mean concentration,
//     i0 = k sqrt(cbar_e (c_max - c_se) c_se);
//   * the concentration overpotential of the liquid,
//     (2 R T / F)(1 - t+) [mean_p ln u - mean_n ln u],
//     the ln-term of phi_e (the P2D's kappa_D, thermodynamic factor 1),
//     negative on discharge (the anode side is the richer);
// the ohmic drops stay the SPM's R_ohm at c_e0 (their concentration
// dependence is a higher-order correction in Marquis et al.).
#pragma once

#include <array>
#include <cmath>

#include "fchps/components/battery/spm.hpp"

namespace fchps::battery {

template <int Nr = 11, int Ne_n = 3, int Ne_s = 2, int Ne_p = 3, class P = double>
struct SpmeModel {
  static_assert(Ne_n >= 1 && Ne_s >= 1 && Ne_p >= 1, "SpmeModel needs at least one cell per region");
  static constexpr int Ne = Ne_n + Ne_s + Ne_p;
  static constexpr int ce0_index = Nr + 1;  // first electrolyte state
  static constexpr int nx = Nr + 1 + Ne, nu = 1, ny = 1;
  static constexpr bool affine_in_x = true;  // linear diffusion in the particle and the electrolyte (ExtendedKalmanFilter)

  SpmWithAnodeLag<Nr, P> lag;  // cathode particle, anode lag, kinetics, ohmic drops
  // Electrolyte (always double: not among Table 2's parameters).
  double L_s = 0;                            // m, separator thickness
  double eps_e_n = 0, eps_e_s = 0, eps_e_p = 0;  // 1, porosities
  double brug = 1.5, D_e = 0, t_plus = 0;    // 1, m^2/s, 1

  static SpmeModel from(const CellParams& c, double soc_anchor = 1.0) {
    SpmeModel m;
    m.lag.spm = SingleParticleModel<Nr, P>::from(c, soc_anchor);
    m.L_s = c.L_sep;
    m.eps_e_n = c.neg.eps_e, m.eps_e_s = c.eps_e_sep, m.eps_e_p = c.pos.eps_e;
    m.brug = c.bruggeman, m.D_e = c.D_e, m.t_plus = c.t_plus;
    return m;
  }
  template <class Q> SpmeModel<Nr, Ne_n, Ne_s, Ne_p, Q> with_parameters() const {
    SpmeModel<Nr, Ne_n, Ne_s, Ne_p, Q> m;
    m.lag = lag.template with_parameters<Q>();
    m.L_s = L_s, m.eps_e_n = eps_e_n, m.eps_e_s = eps_e_s, m.eps_e_p = eps_e_p;
    m.brug = brug, m.D_e = D_e, m.t_plus = t_plus;
    return m;
  }

  // Cell k of the electrolyte: width [m] and porosity.
  double dx(int k) const {
    return k < Ne_n ? lag.spm.L_n / Ne_n : k < Ne_n + Ne_s ? L_s / Ne_s : lag.spm.L_p / Ne_p;
  }
  double eps(int k) const { return k < Ne_n ? eps_e_n : k < Ne_n + Ne_s ? eps_e_s : eps_e_p; }

  template <class T> void f(const T* x, const double* u, T* dxdt) const {
    lag.f(x, u, dxdt);
    const double I = u[0], F = kFaraday, c0 = lag.spm.c_e0;
    const auto A = lag.spm.A;
    const T* ue = x + ce0_index;
    T* due = dxdt + ce0_index;
    // (1 - t+) a_s j / c_e0 per unit volume of electrode, a_s j = +-I / (F A L).
    const auto source_n = (1.0 - t_plus) * I / (F * A * lag.spm.L_n * c0);
    const auto source_p = -(1.0 - t_plus) * I / (F * A * lag.spm.L_p * c0);
    for (int k = 0; k < Ne; ++k) {
      if (k < Ne_n) due[k] = T(0.0) + source_n;
      else if (k < Ne_n + Ne_s) due[k] = T(0.0);
      else due[k] = T(0.0) + source_p;
    }
    for (int k = 1; k < Ne; ++k) {  // face between k-1 and k: flux +x per unit area
      const double r = dx(k - 1) / (2.0 * std::pow(eps(k - 1), brug) * D_e) + dx(k) / (2.0 * std::pow(eps(k), brug) * D_e);
      const T N = -(ue[k] - ue[k - 1]) / r;
      due[k - 1] -= N / dx(k - 1);
      due[k] += N / dx(k);
    }
    for (int k = 0; k < Ne; ++k) due[k] = due[k] / eps(k);
  }

  template <class T> void h(const T* x, const double* u, T* y) const {
    const double I = u[0], c0 = lag.spm.c_e0;
    const T* ue = x + ce0_index;
    T mean_n{}, mean_p{}, ln_n{}, ln_p{};
    for (int k = 0; k < Ne_n; ++k) {
      const T c = smooth_positive(ue[k], 1e-6);
      mean_n += c / double(Ne_n);
      ln_n += log(c) / double(Ne_n);
    }
    for (int k = Ne_n + Ne_s; k < Ne; ++k) {
      const T c = smooth_positive(ue[k], 1e-6);
      mean_p += c / double(Ne_p);
      ln_p += log(c) / double(Ne_p);
    }
    const double diff_pot = 2.0 * kGas * lag.spm.temperature / kFaraday * (1.0 - t_plus);
    const T xn = lag.anode_surface(x, I);
    y[0] = lag.spm.voltage_at(x, I, xn, T(c0 * mean_n), T(c0 * mean_p)) + diff_pot * (ln_p - ln_n);
  }

  std::array<double, nx> uniform_state(double soc) const {  // at rest: electrolyte uniform at c_e0
    std::array<double, nx> x{};
    const auto particle = lag.uniform_state(soc);
    for (int k = 0; k <= Nr; ++k) x[k] = particle[k];
    for (int k = 0; k < Ne; ++k) x[ce0_index + k] = 1.0;
    return x;
  }
  // Lithium in the electrolyte per unit plate area over c_e0 [m]: sum eps dx u (constant).
  template <class T> T electrolyte_inventory(const T* x) const {
    T s{};
    for (int k = 0; k < Ne; ++k) s += eps(k) * dx(k) * x[ce0_index + k];
    return s;
  }
};

// The cathode particle model (SocObserver's SOC of the state).
template <int Nr, int Ne_n, int Ne_s, int Ne_p, class P>
const SingleParticleModel<Nr, P>& cathode_model(const SpmeModel<Nr, Ne_n, Ne_s, Ne_p, P>& m) {
  return m.lag.spm;
}
template <int Nr, int Ne_n, int Ne_s, int Ne_p, class P>
SingleParticleModel<Nr, P>& cathode_model(SpmeModel<Nr, Ne_n, Ne_s, Ne_p, P>& m) {
  return m.lag.spm;
}

}  // namespace fchps::battery
