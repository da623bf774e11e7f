// Flow elements between two volumes: they own the port flows (10 rows each)
// and carry the composition and temperature of the upstream port
// (gas::transport, a select on the flow sign). § are sections of
// docs/references/fuel-cell.md.
//  - LinearOrifice:     W = k (p_a - p_b)                         (§1.5, §1.7)
//  - Nozzle:            compressible throttle, subcritical/choked (§1.8)
//  - ProportionalValve: W = K1 (K2 p_ref - p_b), humidified       (§1.9)
#pragma once

#include "fchps/components/gas/gas_port.hpp"

namespace fchps::gas {

// Linearised nozzle W = k (p_a - p_b), p the total pressures.
class LinearOrifice : public Atomic<LinearOrifice> {
 public:
  LinearOrifice(std::string name, double k)  // [kg/(s Pa)]
      : Atomic(std::move(name)), k(*this, "k", k, "kg/(s.Pa)", "flow coefficient", Bounds::positive()) {}
  std::string type_name() const override { return "gas.LinearOrifice"; }
  GasPort a{*this, "a"}, b{*this, "b"};
  template <class U> void equations(Local<U>& e) const {
    transport(e, flows, a, b, U(k() * (total_pressure(e, a) - total_pressure(e, b))));
  }

  void start(double* x, double*) const override { start_explicit(*this, x, transport_rows(flows, a, b)); }
 private:
  EqArray flows = equation_array("flow", 10);
 public:
  Parameter k;
};

// Flow function of the compressible nozzle (§1.8), mass flow for
// p_up >= p_down >= 0:
//   pr = p_down/p_up > pr_crit = (2/(gamma+1))^(gamma/(gamma-1)):
//     W = C_D A_T p_up/sqrt(R T_up) pr^(1/gamma) sqrt(2 gamma/(gamma-1) (1 - pr^((gamma-1)/gamma)))
//   else (choked):
//     W = C_D A_T p_up/sqrt(R T_up) sqrt(gamma) (2/(gamma+1))^((gamma+1)/(2(gamma-1)))
// The two branches (a select) meet with equal value and slope at pr_crit
// (the subcritical law has its maximum there). The root near pr = 1 is
// regularised (gas::regularized_sqrt, width sqrt_delta) so that dW/dp stays
// finite at zero flow (1/sqrt(sqrt_delta) there); bias sqrt_delta^2/(4 x^2),
// 1e-11 at the fuel cell's reference point (§2).
// R is whatever the model puts inside sqrt(R T): the reactant-flow model of
// §1.8 puts the universal 8.314 there (erratum 6).
template <class U>
U nozzle_flow(const U& p_up, const U& p_down, const U& T_up, double C_D, double A_T, double gamma, double R,
              double sqrt_delta = 1e-6) {
  const double pr_crit = std::pow(2.0 / (gamma + 1.0), gamma / (gamma - 1.0));
  const U pr = p_down / p_up;
  const U scale = C_D * A_T * p_up / sqrt(R * T_up);
  const bool choked = value_of(pr) <= pr_crit;
  // Keep pr inside (0, 1] in the branch that is not taken, so it stays finite.
  const U pr_sub = select(choked, U(pr_crit) + 0.0 * pr, pr);
  const U x = 1.0 - pow(pr_sub, (gamma - 1.0) / gamma);
  const U subcritical = pow(pr_sub, 1.0 / gamma) * sqrt(2.0 * gamma / (gamma - 1.0)) * regularized_sqrt(x, sqrt_delta);
  const double choked_value = std::sqrt(gamma) * std::pow(2.0 / (gamma + 1.0), (gamma + 1.0) / (2.0 * (gamma - 1.0)));
  return scale * select(choked, U(choked_value) + 0.0 * pr, subcritical);
}

// The throttle between a and b, either direction (upstream = higher pressure).
class Nozzle : public Atomic<Nozzle> {
 public:
  // C_D [1], A_T [m^2], gamma [1], R: the gas constant inside sqrt(R T).
  Nozzle(std::string name, double C_D, double A_T, double gamma, double R)
      : Atomic(std::move(name)),
        C_D(*this, "C_D", C_D, "1", "discharge coefficient", Bounds::positive()),
        A_T(*this, "A_T", A_T, "m2", "throat area", Bounds::positive()),
        gamma(*this, "gamma", gamma, "1", "ratio of specific heats", {1.0, 2.0, true}),
        R(*this, "R", R, "J/(mol.K)", "gas constant inside sqrt(R T) (§1.8)", Bounds::positive()),
        sqrt_delta(*this, "sqrt_delta", 1e-6, "1", "regularisation of the root at zero flow", Bounds::positive()) {}
  std::string type_name() const override { return "gas.Nozzle"; }
  GasPort a{*this, "a"}, b{*this, "b"};
  template <class U> void equations(Local<U>& e) const {
    const U pa = total_pressure(e, a), pb = total_pressure(e, b);
    const bool forward = value_of(pa) >= value_of(pb);
    const U magnitude = nozzle_flow(select(forward, pa, pb), select(forward, pb, pa), select(forward, e(a.T), e(b.T)),
                                    C_D(), A_T(), gamma(), R(), sqrt_delta());
    transport(e, flows, a, b, select(forward, magnitude, -magnitude));
  }

  void start(double* x, double*) const override { start_explicit(*this, x, transport_rows(flows, a, b)); }
 private:
  EqArray flows = equation_array("flow", 10);
 public:
  Parameter C_D, A_T, gamma, R, sqrt_delta;
};

// Proportional hydrogen valve (§1.9): total wet-gas flow
//   W = K1 (K2 p_ref - p_b),  p_ref a signal (the supply-manifold pressure),
// delivered humidified to phi_out at the outlet pressure p_b and the supply
// temperature (the anode inlet humidifier of §1.9):
//   omega = (M_v/M_dry) phi p_sat / (p_b - phi p_sat),
//   W_v = W omega/(1+omega),  W_i = W X_dry,i/(1+omega).
// phi_out = 0 delivers the supply's dry gas. Reverse flow (W < 0) carries
// the outlet volume's composition back.
class ProportionalValve : public Atomic<ProportionalValve> {
 public:
  // K1 [kg/(s Pa)], K2 [1], phi_out [1].
  ProportionalValve(std::string name, double K1, double K2, double phi_out, SaturationPressure p_sat_correlation)
      : Atomic(std::move(name)),
        p_sat_correlation(p_sat_correlation),
        K1(*this, "K1", K1, "kg/(s.Pa)", "proportional gain", Bounds::positive()),
        K2(*this, "K2", K2, "1", "pressure ratio held across the valve", Bounds::positive()),
        phi_out(*this, "phi_out", phi_out, "1", "relative humidity of the delivered gas", Bounds::range(0, 1)) {}
  std::string type_name() const override { return "gas.ProportionalValve"; }
  GasPort a{*this, "a"}, b{*this, "b"};
  RealInput p_ref{*this, "p_ref"};

  template <class U> void equations(Local<U>& e) const {
    const U pb = total_pressure(e, b);
    const U W = K1() * (K2() * e(p_ref.u) - pb);
    const bool forward = value_of(W) >= 0.0;
    // Forward: dry part of the supply gas, humidified at the outlet.
    U dry = 1e-9;  // sum_j M_j p_j over the dry species [Pa kg/mol]
    U moles = 1e-9;
    for (int i = 0; i < H2O; ++i) {
      dry = dry + kMolarMass[i] * e(a.p[i]);
      moles = moles + e(a.p[i]);
    }
    const U M_dry = dry / moles;
    const U pv = phi_out() * p_sat(p_sat_correlation, e(a.T));
    const U omega = kMolarMass[H2O] / M_dry * pv / smooth_positive(pb - pv, 1.0);
    const auto Xb = mass_fractions(e, b);
    for (int i = 0; i < kSpecies; ++i) {
      const U X_fwd = i == H2O ? omega / (1.0 + omega) : kMolarMass[i] * e(a.p[i]) / dry / (1.0 + omega);
      const U Wi = W * select(forward, X_fwd, Xb[i]);
      e[flows[i]] = e(a.W[i]) - Wi;
      e[flows[kSpecies + 1 + i]] = e(b.W[i]) + Wi;
    }
    const U WT = W * select(forward, e(a.T), e(b.T));
    e[flows[kSpecies]] = e(a.WT) - WT;
    e[flows[2 * kSpecies + 1]] = e(b.WT) + WT;
  }

  void start(double* x, double*) const override { start_explicit(*this, x, transport_rows(flows, a, b)); }
 private:
  EqArray flows = equation_array("flow", 10);
 public:
  const SaturationPressure p_sat_correlation;  // of the delivered humidity
  Parameter K1, K2, phi_out;
};

}  // namespace fchps::gas
