// Boundary conditions: infinite reservoirs that fix the gas state at their
// port and take whatever flow the network delivers. § are sections of
// docs/references/fuel-cell.md.
#pragma once

#include "fchps/components/gas/gas_port.hpp"

namespace fchps::gas {

// Ambient humid air (§1.2, §1.6): p_v = phi p_sat(T), p_O2 = y_O2 (p - p_v),
// p_N2 = (1 - y_O2)(p - p_v). Source for the compressor, sink for the
// return-manifold throttle.
class Ambient : public Atomic<Ambient> {
 public:
  // p [Pa], T [K], relative humidity phi, O2 mole fraction of the dry air.
  Ambient(std::string name, double p, double T, double phi, double y_O2_dry, SaturationPressure p_sat_correlation)
      : Atomic(std::move(name)),
        p_sat_correlation(p_sat_correlation),
        p(*this, "p", p, "Pa", "pressure", Bounds::positive()),
        T(*this, "T", T, "K", "temperature", Bounds::positive()),
        phi(*this, "phi", phi, "1", "relative humidity", Bounds::range(0, 1)),
        y_O2_dry(*this, "y_O2_dry", y_O2_dry, "1", "O2 mole fraction of dry air", Bounds::range(0, 1)) {}
  std::string type_name() const override { return "gas.Ambient"; }
  GasPort port{*this, "port"};

  double vapour_fraction() const { return phi() * gas::p_sat(p_sat_correlation, T()) / p(); }  // y_v = p_v / p
  std::array<double, kSpecies> partial_pressures() const { return humid_air(p(), y_O2_dry(), vapour_fraction()); }
  template <class U> void equations(Local<U>& e) const {
    const auto pp = partial_pressures();
    set_state(e, state, port, U(T()), {U(pp[0]), U(pp[1]), U(pp[2]), U(pp[3])});
  }
  void start(double* x, double*) const override { start_state(x, port, T(), partial_pressures()); }

 private:
  EqArray state = equation_array("state", 5);
 public:
  const SaturationPressure p_sat_correlation;  // of the ambient vapour
  Parameter p, T, phi, y_O2_dry;
};

// Hydrogen tank (§1.9): dry H2 at pressure p and temperature T. The anode
// valve's flow law does not depend on the tank pressure; it only names the
// supplied gas (its composition and temperature).
class HydrogenTank : public Atomic<HydrogenTank> {
 public:
  HydrogenTank(std::string name, double p, ParameterSource T)  // [Pa], [K]
      : Atomic(std::move(name)),
        p(*this, "p", p, "Pa", "tank pressure", Bounds::positive()),
        T(*this, "T", T, "K", "supply temperature", Bounds::positive()) {}
  std::string type_name() const override { return "gas.HydrogenTank"; }
  GasPort port{*this, "port"};
  template <class U> void equations(Local<U>& e) const {
    set_state(e, state, port, U(T()), {U(0.0), U(0.0), U(p()), U(0.0)});
  }
  void start(double* x, double*) const override { start_state(x, port, T(), {0.0, 0.0, p(), 0.0}); }

 private:
  EqArray state = equation_array("state", 5);
 public:
  Parameter p;
  SharedParameter T;
};

}  // namespace fchps::gas
