// A battery cycler channel: constant current until the device's voltage
// reaches a limit, then (by choice) stop, hold the voltage (constant-voltage
// step, ending when the current has tapered to i_end), or rest at zero
// current. The switch is a root of the voltage, found exactly by IDA; the
// mode is a discrete state, so the run restarts consistently in the new mode.
// Pins p, n go to the device's p, n; I_set > 0 draws current out of the
// device's p (discharge), I_set < 0 charges it. Outputs: i (current drawn
// from the device's p), v = p.v - n.v.
#pragma once

#include <cmath>
#include <sstream>

#include "fchps/components/electrical/one_port.hpp"

namespace fchps::electrical {

enum class CyclerAfterLimit { Stop = 0, ConstantVoltage = 1, Rest = 2 };

class Cycler : public OnePort<Cycler> {
 public:
  Cycler(std::string name, double current_A, double v_limit_V, CyclerAfterLimit after, double i_end_A = 0.0)
      : OnePort(std::move(name)),
        I_set(*this, "I_set", current_A, "A", "constant current (> 0 discharges the device)"),
        v_limit(*this, "v_limit", v_limit_V, "V", "voltage at which the constant-current step ends", Bounds::positive()),
        i_end(*this, "i_end", i_end_A, "A", "current magnitude that ends the constant-voltage step",
              Bounds::non_negative()) {
    after_ = after;
    if (current_A == 0.0) throw ModelError("cycler '" + this->name() + "': I_set must not be zero");
  }
  std::string type_name() const override { return "electrical.Cycler"; }
  Var i = variable("i", {.unit = "A", .description = "current drawn from the device's p"});
  Var v = variable("v", {.unit = "V", .description = "device voltage p.v - n.v"});

  // Modes, as the values of the discrete state `mode`.
  static constexpr double CC = 0, CV = 1, Rest = 2;
  template <class T> void equations(Local<T>& e) const {
    const double m = e(mode);
    e[current_def] = e(i) - through(e);
    e[voltage_def] = e(v) - across(e);
    e[law] = select(m == CC, e(i) - I_set(), select(m == CV, e(v) - v_limit(), e(i) + 0.0 * e(v)));
  }
  void reset(double, double* d) const override { d[mode.index] = CC; }
  int root_count() const override { return 2; }
  void roots(const Local<double>& e, double* g) const override {
    const double direction = I_set() > 0 ? 1.0 : -1.0;  // discharge: v falls to the limit
    g[0] = e(mode) == CC ? direction * (e(v) - v_limit()) : 1.0;
    g[1] = e(mode) == CV ? std::abs(e(i)) - i_end() : 1.0;
  }
  void on_event(EventContext& ctx) const override {
    std::ostringstream why;
    if (ctx.which == 0) {
      if (after_ == CyclerAfterLimit::ConstantVoltage) return ctx.set(mode, CV);
      if (after_ == CyclerAfterLimit::Rest) return ctx.set(mode, Rest);
      why << "cycler '" << path() << "': voltage limit " << v_limit() << " V reached at t = " << ctx.t << " s";
    } else {
      why << "cycler '" << path() << "': constant-voltage step ended, |i| = " << i_end() << " A at t = " << ctx.t << " s";
    }
    ctx.stop(why.str());
  }

 private:
  CyclerAfterLimit after_ = CyclerAfterLimit::Stop;
  Discrete mode = discrete("mode", CC);
  Eq current_def = equation("current"), voltage_def = equation("voltage"),
     law = equation("law");

 public:
  Parameter I_set, v_limit, i_end;
};

}  // namespace fchps::electrical
