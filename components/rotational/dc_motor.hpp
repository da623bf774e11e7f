// A permanent-magnet DC motor: armature with resistance R_a (and optional
// inductance), back-emf k_v w, shaft torque eta k_t i delivered to the flange.
//   v = R_a i + L_a di/dt + k_v w,     tau_shaft = eta k_t i
// (Pukrushpan's compressor motor: tau_cm = eta_cm k_t / R_cm (v_cm - k_v w_cp),
// the L_a = 0 case.) With L_a = 0 the armature current is algebraic.
#pragma once

#include "fchps/components/electrical/one_port.hpp"
#include "fchps/components/rotational/flange.hpp"

namespace fchps::rotational {

class DCMotor : public electrical::OnePort<DCMotor> {
 public:
  DCMotor(std::string name, double k_t, double k_v, double R_a, double eta = 1.0, double L_a = 0.0)
      : OnePort(std::move(name)),
        k_t(*this, "k_t", k_t, "N.m/A", "torque constant", Bounds::positive()),
        k_v(*this, "k_v", k_v, "V.s/rad", "back-emf constant", Bounds::positive()),
        R_a(*this, "R_a", R_a, "Ohm", "armature resistance", Bounds::positive()),
        eta(*this, "eta", eta, "1", "mechanical efficiency", {0.0, 1.0, true}),
        L_a(*this, "L_a", L_a, "H", "armature inductance (0: algebraic current)", Bounds::non_negative()) {}
  std::string type_name() const override { return "rotational.DCMotor"; }
  Flange flange{*this, "flange"};
  Var i = variable("i", {.unit = "A", .nominal = 10.0, .description = "armature current"});

  template <class T> void equations(Local<T>& e) const {
    e[current] = through(e) - e(i);
    // L_a = 0 must leave di/dt out of the equation altogether (then i is algebraic):
    // structure follows the parameter values at flattening time.
    const T inductive = L_a() > 0 ? L_a() * e.der(i) : T(0.0);
    e[armature] = across(e) - R_a() * e(i) - inductive - k_v() * e(flange.w);
    e[torque] = e(flange.tau) + eta() * k_t() * e(i);  // delivers eta k_t i to the shaft
  }

 private:
  Eq current = equation("current"), armature = equation("armature"),
     torque = equation("torque");
 public:
  Parameter k_t, k_v, R_a, eta, L_a;
};

}  // namespace fchps::rotational
