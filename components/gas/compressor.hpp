// Centrifugal compressor on a rotational flange, by its static map
// (compressor_map.hpp; docs/references/fuel-cell.md §1.3): it takes the load
// torque tau_cp from the shaft whose speed w is the flange's (the shaft
// inertia and the DC motor of §1.4 are separate components on the same
// flange).
#pragma once

#include "fchps/components/gas/compressor_map.hpp"
#include "fchps/components/gas/gas_port.hpp"
#include "fchps/components/rotational/flange.hpp"

namespace fchps::gas {

class Compressor : public Atomic<Compressor> {
 public:
  // w_guess [rad/s]: the start guess of the shaft speed if nothing else sets it.
  Compressor(std::string name, const CompressorConstants& k, const CompressorMap& map, double w_guess)
      : Atomic(std::move(name)),
        map(map),
        d_c(*this, "d_c", k.d_c, "m", "impeller diameter", Bounds::positive()),
        eta(*this, "eta", k.eta, "1", "isentropic efficiency (constant)", {0.0, 1.0, true}),
        C_p(*this, "C_p", k.C_p, "J/(kg.K)", "specific heat of air", Bounds::positive()),
        gamma(*this, "gamma", k.gamma, "1", "ratio of specific heats", {1.0, 2.0, true}),
        R_a(*this, "R_a", k.R_a, "J/(kg.K)", "air gas constant (Mach number)", Bounds::positive()),
        rho_a(*this, "rho_a", k.rho_a, "kg/m3", "air density of the normalised flow", Bounds::positive()),
        w_guess(*this, "w_guess", w_guess, "rad/s",
                "start guess of the shaft speed if nothing else sets it", Bounds::positive()) {}
  std::string type_name() const override { return "gas.Compressor"; }
  GasPort a{*this, "a"}, b{*this, "b"};  // inlet, outlet
  rotational::Flange flange{*this, "flange"};
  RealOutput W{*this, "W", {.unit = "kg/s", .nominal = 1e-2}};  // W_cp

  CompressorConstants constants() const { return {d_c(), eta(), C_p(), gamma(), R_a(), rho_a()}; }
  template <class U> void equations(Local<U>& e) const {
    const auto op = compressor_map(e(flange.w), total_pressure(e, a), e(a.T), total_pressure(e, b), constants(), map);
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
  const CompressorMap map;  // the fit's coefficients (structural, not parameters)
  Parameter d_c, eta, C_p, gamma, R_a, rho_a, w_guess;
};

}  // namespace fchps::gas
