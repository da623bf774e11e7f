// The static map of a centrifugal compressor by the Jensen & Kristensen
// curve fit (docs/references/fuel-cell.md §1.3): flow, outlet temperature
// and load torque from the shaft speed and the pressures. The fit's
// coefficients and the machine's constants belong to the compressor
// modelled: the caller passes them (fuelcell::pukrushpan2004 has the
// compressor of Pukrushpan et al.).
#pragma once

#include <array>

#include "fchps/components/gas/gas_port.hpp"

namespace fchps::gas {

struct CompressorConstants {
  double d_c;    // impeller diameter [m]
  double eta;    // isentropic efficiency [1]
  double C_p;    // specific heat of air [J/(kg K)]
  double gamma;  // ratio of specific heats [1]
  double R_a;    // gas constant of air [J/(kg K)] (Mach number)
  double rho_a;  // air density of the normalised flow [kg/m^3]
};

// Regression coefficients of the map in the inlet Mach number M, highest
// power first: Phi_max(M), beta(M), Psi_max(M).
struct CompressorMap {
  std::array<double, 5> Phi_max;
  std::array<double, 3> beta;
  std::array<double, 6> Psi_max;
};

template <class U>
struct CompressorPoint {
  U W;      // mass flow [kg/s]
  U T_out;  // outlet temperature [K]
  U tau;    // load torque [N m]
};

template <class U, std::size_t N>
U horner(const std::array<double, N>& c, const U& x) {
  U r = c[0] + 0.0 * x;
  for (std::size_t k = 1; k < N; ++k) r = r * x + c[k];
  return r;
}

// The map at shaft speed w [rad/s], inlet (p_in, T_in), outlet pressure p_out.
// Regularisations (documented, none active at normal operation):
//  - w enters as smooth_positive(w, 1 rad/s): U_c^2 and tau ~ 1/w stay finite at rest;
//  - the exponent beta (Psi/Psi_max - 1) is capped at 30 beyond surge;
//  - W = smooth_positive(W_map, 1e-5 kg/s): the flow is clipped at 0 beyond
//    surge (§1.3 note); bias 5e-10 kg/s at the reference point (§2).
template <class U>
CompressorPoint<U> compressor_map(const U& w, const U& p_in, const U& T_in, const U& p_out,
                                  const CompressorConstants& k, const CompressorMap& map) {
  const U w_pos = smooth_positive(w, 1.0);
  const U sqrt_theta = sqrt(T_in / 288.0);
  const U delta = p_in / 101325.0;
  const U U_c = 0.5 * k.d_c * w_pos / sqrt_theta;                   // blade tip speed [m/s]
  const U head = pow(p_out / p_in, (k.gamma - 1.0) / k.gamma) - 1.0;  // (PR)^((gamma-1)/gamma) - 1
  const U Psi = k.C_p * T_in * head / (0.5 * U_c * U_c);
  const U M = U_c / sqrt(k.gamma * k.R_a * T_in);
  const U Phi_max = horner(map.Phi_max, M), beta = horner(map.beta, M), Psi_max = horner(map.Psi_max, M);
  const U arg = beta * (Psi / Psi_max - 1.0);
  const U arg_capped = select(value_of(arg) < 30.0, arg, U(30.0) + 0.0 * arg);
  const U Phi = Phi_max * (1.0 - exp(arg_capped));
  const U W_cr = Phi * k.rho_a * (0.25 * 3.141592653589793) * k.d_c * k.d_c * U_c;
  const U W = smooth_positive(W_cr * delta / sqrt_theta, 1e-5);
  const U T_out = T_in + T_in / k.eta * head;
  const U tau = k.C_p * T_in / (w_pos * k.eta) * head * W;
  return {W, T_out, tau};
}

}  // namespace fchps::gas
