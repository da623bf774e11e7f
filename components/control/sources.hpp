// Signal sources: constant and step.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::control {

class Constant : public Atomic<Constant> {
 public:
  Constant(std::string name, double value) : Atomic(std::move(name)), k(*this, "k", value, "1", "output value") {}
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
  Step(std::string name, double height, double t_step, double offset = 0.0)
      : Atomic(std::move(name)),
        height(*this, "height", height, "1", "step height"),
        offset(*this, "offset", offset, "1", "value before the step"),
        t_step(*this, "t_step", t_step, "s", "time of the step") {}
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
