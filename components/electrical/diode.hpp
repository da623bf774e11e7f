// A Shockley diode: i = Is (exp(v / (n Vt)) - 1).
#pragma once
#include "fchps/components/electrical/pin.hpp"

namespace fchps::electrical {

class Diode : public Atomic<Diode> {
 public:
  Diode(std::string name, double i_s = 1e-12, double n_vt = 0.02585)
      : Atomic(std::move(name)),
        Is(*this, "Is", i_s, "A", "saturation current", Bounds::positive()),
        nVt(*this, "nVt", n_vt, "V", "ideality x thermal voltage", Bounds::positive()) {}
  std::string type_name() const override { return "electrical.Diode"; }

  Pin p{*this, "p"}, n{*this, "n"};

  template <class T> void equations(Local<T>& e) const {
    e[current_balance] = e(p.i) + e(n.i);
    e[shockley] = e(p.i) - Is() * (exp((e(p.v) - e(n.v)) / nVt()) - 1.0);
  }

 private:
  Eq current_balance = equation("current_balance");
  Eq shockley = equation("shockley");
 public:
  Parameter Is, nVt;
};

}  // namespace fchps::electrical
