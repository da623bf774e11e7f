// A Shockley diode: i = Is (exp(v / (n Vt)) - 1).
#pragma once
#include "fchps/components/electrical/one_port.hpp"

namespace fchps::electrical {

class Diode : public OnePort<Diode> {
 public:
  Diode(std::string name, double i_s = 1e-12, double n_vt = 0.02585)
      : OnePort(std::move(name)),
        Is(*this, "Is", i_s, "A", "saturation current", Bounds::positive()),
        nVt(*this, "nVt", n_vt, "V", "ideality x thermal voltage", Bounds::positive()) {}
  std::string type_name() const override { return "electrical.Diode"; }

  template <class T> void equations(Local<T>& e) const {
    e[shockley] = through(e) - Is() * (exp(across(e) / nVt()) - 1.0);
  }

 private:
  Eq shockley = equation("shockley");
 public:
  Parameter Is, nVt;
};

}  // namespace fchps::electrical
