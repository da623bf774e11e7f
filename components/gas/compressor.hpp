// Centrifugal compressor, Jensen & Kristensen static map
// (docs/references/fuel-cell.md §1.3), on a
// rotational flange: it takes the load torque tau_cp from the shaft whose
// speed w is the flange's (the shaft inertia and the DC motor of §1.4 are
// separate components on the same flange).
#pragma once

#include "components/fuelcell/pukrushpan2004.hpp"
#include "components/gas/gas_port.hpp"
#include "components/rotational/flange.hpp"

namespace fchps::gas {

namespace b1 = fuelcell::pukrushpan2004;

struct CompressorConstants {
  double d_c = b1::d_c, eta = b1::eta_cp, C_p = b1::C_p, gamma = b1::gamma, R_a = b1::R_a, rho_a = b1::rho_a;
};

template <class U>
struct CompressorPoint {
  U W;      // mass flow [kg/s]
  U T_out;  // outlet temperature [K]
  U tau;    // load torque [N m]
};

// §1.3 regression coefficients, highest power first.
inline constexpr double kMapA[5] = {-3.69906e-5, 2.70399e-4, -5.36235e-4, -4.63685e-5, 2.21195e-3};  // Phi_max(M)
inline constexpr double kMapB[3] = {1.76567, -1.34837, 2.44419};                                      // beta(M)
inline constexpr double kMapC[6] = {-9.78755e-3, 0.10581, -0.42937, 0.80121, -0.68344, 0.43331};     // Psi_max(M)

template <class U, int N>
U horner(const double (&c)[N], const U& x) {
  U r = c[0] + 0.0 * x;
  for (int k = 1; k < N; ++k) r = r * x + c[k];
  return r;
}

// The map at shaft speed w [rad/s], inlet (p_in, T_in), outlet pressure p_out.
// Regularisations (documented, none active at normal operation):
//  - w enters as smooth_positive(w, 1 rad/s): U_c^2 and tau ~ 1/w stay finite at rest;
//  - the exponent beta (Psi/Psi_max - 1) is capped at 30 beyond surge;
//  - W = smooth_positive(W_map, 1e-5 kg/s): the flow is clipped at 0 beyond
//    surge (§1.3 note); bias 5e-10 kg/s at the B1 point.
template <class U>
CompressorPoint<U> compressor_map(const U& w, const U& p_in, const U& T_in, const U& p_out,
                                  const CompressorConstants& k = {}) {
  const U w_pos = smooth_positive(w, 1.0);
  const U sqrt_theta = sqrt(T_in / 288.0);
  const U delta = p_in / 101325.0;
  const U U_c = 0.5 * k.d_c * w_pos / sqrt_theta;                   // blade tip speed [m/s]
  const U head = pow(p_out / p_in, (k.gamma - 1.0) / k.gamma) - 1.0;  // (PR)^((gamma-1)/gamma) - 1
  const U Psi = k.C_p * T_in * head / (0.5 * U_c * U_c);
  const U M = U_c / sqrt(k.gamma * k.R_a * T_in);
  const U Phi_max = horner(kMapA, M), beta = horner(kMapB, M), Psi_max = horner(kMapC, M);
  const U arg = beta * (Psi / Psi_max - 1.0);
  const U arg_capped = select(value_of(arg) < 30.0, arg, U(30.0) + 0.0 * arg);
  const U Phi = Phi_max * (1.0 - exp(arg_capped));
  const U W_cr = Phi * k.rho_a * (0.25 * 3.141592653589793) * k.d_c * k.d_c * U_c;
  const U W = smooth_positive(W_cr * delta / sqrt_theta, 1e-5);
  const U T_out = T_in + T_in / k.eta * head;
  const U tau = k.C_p * T_in / (w_pos * k.eta) * head * W;
  return {W, T_out, tau};
}

class Compressor : public Atomic<Compressor> {
 public:
  explicit Compressor(std::string name, double d_c = b1::d_c, double eta = b1::eta_cp)
      : Atomic(std::move(name)),
        d_c(*this, "d_c", d_c, "m", "impeller diameter", Bounds::positive()),
        eta(*this, "eta", eta, "1", "isentropic efficiency (constant, B1)", {0.0, 1.0, true}),
        C_p(*this, "C_p", b1::C_p, "J/(kg.K)", "specific heat of air", Bounds::positive()),
        gamma(*this, "gamma", b1::gamma, "1", "ratio of specific heats", {1.0, 2.0, true}),
        R_a(*this, "R_a", b1::R_a, "J/(kg.K)", "air gas constant (Mach number)", Bounds::positive()),
        rho_a(*this, "rho_a", b1::rho_a, "kg/m3", "air density of the normalised flow", Bounds::positive()),
        w_guess(*this, "w_guess", b1::reference_state::omega_cp, "rad/s",
                "start guess of the shaft speed if nothing else sets it", Bounds::positive()) {}
  std::string type_name() const override { return "gas.Compressor"; }
  GasPort a{*this, "a"}, b{*this, "b"};  // inlet, outlet
  rotational::Flange flange{*this, "flange"};
  RealOutput W{*this, "W", {.unit = "kg/s", .nominal = 1e-2}};  // W_cp

  CompressorConstants constants() const { return {d_c(), eta(), C_p(), gamma(), R_a(), rho_a()}; }
  template <class U> void equations(Local<U>& e) const {
    const auto op = compressor_map(e(flange.w), total_pressure(e, a), e(a.T), total_pressure(e, b), constants());
    const auto X = mass_fractions(e, a);  // forward only: W >= 0
    for (int i = 0; i < kSpecies; ++i) {
      e[flows[i]] = e(a.W[i]) - op.W * X[i];
      e[flows[kSpecies + 1 + i]] = e(b.W[i]) + op.W * X[i];
    }
    e[flows[kSpecies]] = e(a.WT) - op.W * e(a.T);
    e[flows[2 * kSpecies + 1]] = e(b.WT) + op.W * op.T_out;  // delivers the stream at T_cp,out
    e[load] = e(flange.tau) - op.tau;                         // takes tau_cp from the shaft
    e[output] = e(W.y) - op.W;
  }

  void start(double* x, double*) const override {
    if (x[flange.w.index] == 0.0) x[flange.w.index] = w_guess();
    auto rows = transport_rows(flows, a, b);
    rows.push_back({load, flange.tau});
    rows.push_back({output, W.y});
    start_explicit(*this, x, rows);
  }
 private:
  EqArray flows = equation_array("flow", 10);
  Eq load = equation("load_torque"), output = equation("output");
 public:
  Parameter d_c, eta, C_p, gamma, R_a, rho_a, w_guess;
};

}  // namespace fchps::gas
