// Ideal linear elements: ground, resistor, capacitor, inductor.
// Sign convention of every two-pin element (OnePort, one_port.hpp):
// v = p.v - n.v, current p.i flows into p, through the element, and out of
// n (p.i + n.i = 0).
#pragma once

#include "fchps/components/electrical/one_port.hpp"

namespace fchps::electrical {

// Zero potential: the reference of an electrical network.
class Ground : public Atomic<Ground> {
 public:
  explicit Ground(std::string name) : Atomic(std::move(name)) { p.mark_reference(); }
  std::string type_name() const override { return "electrical.Ground"; }
  Pin p{*this, "p"};
  template <class T> void equations(Local<T>& e) const { e[zero_potential] = e(p.v); }

 private:
  Eq zero_potential = equation("zero_potential");
};

class Resistor : public OnePort<Resistor> {
 public:
  Resistor(std::string name, double ohm) : OnePort(std::move(name)), R(*this, "R", ohm, "Ohm", "resistance", Bounds::positive()) {}
  std::string type_name() const override { return "electrical.Resistor"; }
  template <class T> void equations(Local<T>& e) const {
    e[ohm] = across(e) - R() * through(e);  // v = R i
  }
  // Hand-written (the residual is linear); tests check it against AD.
  bool jacobian(const Local<double>&, JacobianWriter& J) const override {
    current_balance_jacobian(J);
    J.add(ohm, p.v, 1.0);
    J.add(ohm, n.v, -1.0);
    J.add(ohm, p.i, -R());
    return true;
  }

 private:
  Eq ohm = equation("ohm");
 public:
  Parameter R;
};

class Capacitor : public OnePort<Capacitor> {
 public:
  Capacitor(std::string name, double farad, double v0 = 0.0)
      : OnePort(std::move(name)),
        C(*this, "C", farad, "F", "capacitance", Bounds::positive()),
        v_start(*this, "v_start", v0, "V", "initial voltage") {
    observable("P", "W", "power into the capacitor, v p.i", [this](const Reading& r) { return r(v) * r(p.i); });
    observable("E", "J", "stored energy, C v^2 / 2", [this](const Reading& r) { return 0.5 * C() * r(v) * r(v); });
  }
  std::string type_name() const override { return "electrical.Capacitor"; }
  Var v = variable("v", {.unit = "V", .description = "voltage p.v - n.v"});
  template <class T> void equations(Local<T>& e) const {
    e[voltage] = e(v) - across(e);
    e[charge] = C() * e.der(v) - through(e);  // C dv/dt = i
  }
  void start(double* x, double*) const override { x[v.index] = v_start(); }

 private:
  Eq voltage = equation("voltage"), charge = equation("charge");
 public:
  Parameter C, v_start;
};

class Inductor : public OnePort<Inductor> {
 public:
  Inductor(std::string name, double henry, double i0 = 0.0)
      : OnePort(std::move(name)),
        L(*this, "L", henry, "H", "inductance", Bounds::positive()),
        i_start(*this, "i_start", i0, "A", "initial current") {}
  std::string type_name() const override { return "electrical.Inductor"; }
  Var i = variable("i", {.unit = "A", .description = "current from p to n"});
  template <class T> void equations(Local<T>& e) const {
    e[current] = through(e) - e(i);
    e[flux] = L() * e.der(i) - across(e);  // L di/dt = v
  }
  void start(double* x, double*) const override { x[i.index] = i_start(); }

 private:
  Eq current = equation("current"), flux = equation("flux");
 public:
  Parameter L, i_start;
};

}  // namespace fchps::electrical
