// Ideal sensors: read a physical quantity onto a signal output.
#pragma once

#include "fchps/components/electrical/one_port.hpp"

namespace fchps::electrical {

// v = p.v - n.v; draws no current.
class VoltageSensor : public Atomic<VoltageSensor> {
 public:
  explicit VoltageSensor(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "electrical.VoltageSensor"; }
  Pin p{*this, "p"}, n{*this, "n"};
  RealOutput v{*this, "v", {.unit = "V"}};
  template <class T> void equations(Local<T>& e) const {
    e[no_current_p] = e(p.i);
    e[no_current_n] = e(n.i);
    e[reading] = e(v.y) - (e(p.v) - e(n.v));
  }

 private:
  Eq no_current_p = equation("no_current_p"), no_current_n = equation("no_current_n"), reading = equation("reading");
};

// i = current from p to n; no voltage drop.
class CurrentSensor : public OnePort<CurrentSensor> {
 public:
  explicit CurrentSensor(std::string name) : OnePort(std::move(name)) {}
  std::string type_name() const override { return "electrical.CurrentSensor"; }
  RealOutput i{*this, "i", {.unit = "A"}};
  template <class T> void equations(Local<T>& e) const {
    e[short_circuit] = across(e);
    e[reading] = e(i.y) - through(e);
  }

 private:
  Eq short_circuit = equation("short_circuit"), reading = equation("reading");
};

}  // namespace fchps::electrical
