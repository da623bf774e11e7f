// Sampled PI controller with output limits (zero-order hold semantics).
//
// At each sample instant t_k = offset + k Ts it reads e_k = r(t_k) - m(t_k)
// and updates
//   I_k = I_(k-1) + Ts e_k                  (integrator, rectangle rule)
//   u_k = clamp(Kp e_k + Ki I_k, u_min, u_max)
// and holds u_k until the next sample. Anti-windup by conditional
// integration: when u_k is clamped and e_k pushes further into the limit,
// I_k = I_(k-1).
#pragma once

#include <algorithm>

#include "fchps/framework/model.hpp"

namespace fchps::control {

class SampledPI : public Atomic<SampledPI> {
 public:
  // unit: of the output u and its limits (V when it drives a voltage source).
  SampledPI(std::string name, double kp, double ki, double period, double u_min, double u_max,
            const std::string& unit = "1")
      : Atomic(std::move(name)),
        Kp(*this, "Kp", kp, "1", "proportional gain"),
        Ki(*this, "Ki", ki, "1/s", "integral gain"),
        Ts(*this, "Ts", period, "s", "sample period", Bounds::positive()),
        u_min(*this, "u_min", u_min, unit, "lower output limit"),
        u_max(*this, "u_max", u_max, unit, "upper output limit") {
    set_unit(u.y, unit);
    if (!(u_min < u_max)) throw ModelError("SampledPI '" + this->name() + "': u_min must be below u_max");
  }
  std::string type_name() const override { return "control.SampledPI"; }
  RealInput reference{*this, "reference"};
  RealInput measurement{*this, "measurement"};
  RealOutput u{*this, "u"};

  template <class T> void equations(Local<T>& e) const { e[hold] = e(u.y) - e(held); }
  double sample_period() const override { return Ts(); }
  void on_event(EventContext& ctx) const override {
    const double error = ctx(reference.u) - ctx(measurement.u);
    const double integral = ctx(this->integral) + Ts() * error;
    const double unclamped = Kp() * error + Ki() * integral;
    const double output = std::clamp(unclamped, u_min(), u_max());
    const bool winding_up = (unclamped > u_max() && error > 0) || (unclamped < u_min() && error < 0);
    if (!winding_up) ctx.set(this->integral, integral);
    ctx.set(held, output);
  }

 private:
  Eq hold = equation("hold");
  Discrete integral = discrete("integral", 0.0);
  Discrete held = discrete("held_output", 0.0);
 public:
  Parameter Kp, Ki, Ts, u_min, u_max;
};

}  // namespace fchps::control
