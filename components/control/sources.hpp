// Signal sources: constant and step.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::control {

class Constant : public Atomic<Constant> {
 public:
  // unit: of the output and of k (a constant driving a PowerLoad is in W).
  Constant(std::string name, double value, const std::string& unit = "1")
      : Atomic(std::move(name)), k(*this, "k", value, unit, "output value") {
    set_unit(y.y, unit);
  }
  std::string type_name() const override { return "control.Constant"; }
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const { e[output] = e(y.y) - k(); }

 private:
  Eq output = equation("output");
 public:
  Parameter k;
};

// y = offset before t_step, offset + height from t_step on. The switch is a
// time event (a known breakpoint): the solver stops exactly at t_step and
// restarts, instead of stepping over a discontinuity.
class Step : public Atomic<Step> {
 public:
  Step(std::string name, double height, double t_step, double offset = 0.0, const std::string& unit = "1")
      : Atomic(std::move(name)),
        height(*this, "height", height, unit, "step height"),
        offset(*this, "offset", offset, unit, "value before the step"),
        t_step(*this, "t_step", t_step, "s", "time of the step") {
    set_unit(y.y, unit);
  }
  std::string type_name() const override { return "control.Step"; }
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const { e[output] = e(y.y) - (offset() + height() * e(stepped)); }
  std::vector<double> time_events(double, double) const override { return {t_step()}; }
  void on_event(EventContext& ctx) const override { ctx.set(stepped, 1.0); }
  void reset(double t0, double* d) const override { d[stepped.index] = t0 > t_step() ? 1.0 : 0.0; }

 private:
  Eq output = equation("output");
  Discrete stepped = discrete("stepped", 0.0);
 public:
  Parameter height, offset, t_step;
};

}  // namespace fchps::control
