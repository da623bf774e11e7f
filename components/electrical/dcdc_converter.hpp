// The averaged DC/DC converter of the paper (Di Domenico et al. 2010,
// eqs. 13-15): an inductor whose current I_conv is switched with duty cycle D.
//   L dI_conv/dt = D v_in - v_out        (13)
//   i_in  = D I_conv                     (14)  drawn from the input (the stack)
//   i_out = I_conv                       delivered at the output
// The paper replaces the converter's output capacitor by the battery; here
// that comes from the topology (the battery's pins connect to `out`), so
// eq. (15), I_batt = I_conv - P_load / v_batt, is the current balance at the
// bus node, not part of this component. Lossless: v_in i_in - v_out i_out = d/dt (L I^2 / 2).
#pragma once

#include "fchps/components/electrical/pin.hpp"

namespace fchps::electrical {

class DCDCConverter : public Atomic<DCDCConverter> {
 public:
  DCDCConverter(std::string name, double henry, double i0 = 0.0)
      : Atomic(std::move(name)),
        L(*this, "L", henry, "H", "inductance", Bounds::positive()),
        I_start(*this, "I_start", i0, "A", "initial inductor current") {
    observable("P_in", "W", "power drawn at the input, v_in D I_conv",
               [this](const Reading& r) { return (r(in_p.v) - r(in_n.v)) * r(in_p.i); });
    observable("P_out", "W", "power delivered at the output, v_out I_conv",
               [this](const Reading& r) { return (r(out_p.v) - r(out_n.v)) * r(I); });
    observable("E_L", "J", "energy stored in the inductor, L I_conv^2 / 2",
               [this](const Reading& r) { return 0.5 * L() * r(I) * r(I); });
  }
  std::string type_name() const override { return "electrical.DCDCConverter"; }
  Pin in_p{*this, "in_p"}, in_n{*this, "in_n"}, out_p{*this, "out_p"}, out_n{*this, "out_n"};
  RealInput D{*this, "D"};  // duty cycle, 0..1
  Var I = variable("I_conv", {.unit = "A", .description = "inductor current"});

  template <class T> void equations(Local<T>& e) const {
    const T v_in = e(in_p.v) - e(in_n.v), v_out = e(out_p.v) - e(out_n.v);
    e[inductor] = L() * e.der(I) - (e(D.u) * v_in - v_out);  // (13)
    e[input_current] = e(in_p.i) - e(D.u) * e(I);              // (14)
    e[input_balance] = e(in_p.i) + e(in_n.i);
    e[output_current] = e(out_p.i) + e(I);  // I_conv leaves through out_p
    e[output_balance] = e(out_p.i) + e(out_n.i);
  }
  void start(double* x, double*) const override { x[I.index] = I_start(); }

 private:
  Eq inductor = equation("inductor"), input_current = equation("input_current"),
     input_balance = equation("input_balance"), output_current = equation("output_current"),
     output_balance = equation("output_balance");
 public:
  Parameter L, I_start;
};

}  // namespace fchps::electrical
