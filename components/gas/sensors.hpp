// Ideal gas sensors: a pressure tap (no flow) and an in-line mass-flow
// meter (no volume, no pressure drop).
#pragma once

#include "fchps/components/gas/gas_port.hpp"

namespace fchps::gas {

// p = total pressure at the port [Pa]; takes no flow.
class PressureSensor : public Atomic<PressureSensor> {
 public:
  explicit PressureSensor(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "gas.PressureSensor"; }
  GasPort port{*this, "port"};
  RealOutput p{*this, "p", {.unit = "Pa", .nominal = 1e5}};
  template <class U> void equations(Local<U>& e) const {
    no_flow(e, rows, port);
    e[reading] = e(p.y) - total_pressure(e, port);
  }

  void start(double* x, double*) const override { start_explicit(*this, x, {{reading, p.y}}); }
 private:
  EqArray rows = equation_array("no_flow", 5);
  Eq reading = equation("reading");
};

// Mass flows from a to b [kg/s]: total W and per species W_O2, W_N2, W_H2, W_v.
class MassFlowSensor : public Atomic<MassFlowSensor> {
 public:
  explicit MassFlowSensor(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "gas.MassFlowSensor"; }
  GasPort a{*this, "a"}, b{*this, "b"};
  RealOutput W{*this, "W", {.unit = "kg/s", .nominal = 1e-2}};
  RealOutput W_O2{*this, "W_O2", {.unit = "kg/s", .nominal = 1e-2}};
  RealOutput W_N2{*this, "W_N2", {.unit = "kg/s", .nominal = 1e-2}};
  RealOutput W_H2{*this, "W_H2", {.unit = "kg/s", .nominal = 1e-2}};
  RealOutput W_v{*this, "W_v", {.unit = "kg/s", .nominal = 1e-2}};
  template <class U> void equations(Local<U>& e) const {
    same_state(e, state, a, b);
    U total = 0.0;
    for (int i = 0; i < kSpecies; ++i) {
      e[pass[i]] = e(a.W[i]) + e(b.W[i]);
      total = total + e(a.W[i]);
    }
    e[pass[kSpecies]] = e(a.WT) + e(b.WT);
    const RealOutput* out[kSpecies] = {&W_O2, &W_N2, &W_H2, &W_v};
    for (int i = 0; i < kSpecies; ++i) e[readings[i]] = e(out[i]->y) - e(a.W[i]);
    e[readings[kSpecies]] = e(W.y) - total;
  }

  void start(double* x, double*) const override { start_same_state(x, a, b); }
 private:
  EqArray state = equation_array("state", 5), pass = equation_array("pass", 5), readings = equation_array("reading", 5);
};

}  // namespace fchps::gas
