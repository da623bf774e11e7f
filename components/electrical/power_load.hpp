// A constant-power load driven by a power signal: it draws i = P / v from
// p to n (P > 0 consumes). A constant-power load has negative incremental
// resistance and no solution below v = 0; when v falls under v_min the run
// stops with an error naming the load instead of wandering into a
// singular Jacobian.
#pragma once

#include <sstream>

#include "fchps/components/electrical/one_port.hpp"

namespace fchps::electrical {

class PowerLoad : public OnePort<PowerLoad> {
 public:
  explicit PowerLoad(std::string name, double v_min = 1.0, double v_guess = 100.0)
      : OnePort(std::move(name)),
        v_min(*this, "v_min", v_min, "V", "lowest admissible voltage", Bounds::positive()),
        v_guess(*this, "v_guess", v_guess, "V", "initial guess of the voltage (selects the high-voltage solution)",
                Bounds::positive()) {}
  std::string type_name() const override { return "electrical.PowerLoad"; }
  RealInput P{*this, "P", "W"};
  template <class T> void equations(Local<T>& e) const {
    e[power] = through(e) * across(e) - e(P.u);  // v i = P, written without a division by v
  }
  // v i = P has two solutions and a singular Jacobian at v = i = 0: start
  // the initialisation from the expected (high) voltage.
  void start(double* x, double*) const override {
    if (x[p.v.index] - x[n.v.index] == 0.0) x[p.v.index] = x[n.v.index] + v_guess();
  }
  int root_count() const override { return 1; }
  void roots(const Local<double>& e, double* g) const override { g[0] = across(e) - v_min(); }
  void on_event(EventContext& ctx) const override {
    std::ostringstream msg;
    msg << "power load '" << path() << "': its voltage collapsed below v_min = " << v_min() << " V at t = " << ctx.t
        << " s while drawing " << ctx(P.u) << " W (the source cannot deliver this power)";
    throw ComponentError(msg.str(), ctx.t);
  }

 private:
  Eq power = equation("power");
 public:
  Parameter v_min, v_guess;
};

}  // namespace fchps::electrical
