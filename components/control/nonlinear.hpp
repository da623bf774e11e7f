// Saturation and rate limiter.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::control {

// y = clamp(u, lo, hi). The kinks stay in one pattern (select).
class Saturation : public Atomic<Saturation> {
 public:
  Saturation(std::string name, double lo, double hi)
      : Atomic(std::move(name)), lo(*this, "lo", lo, "1", "lower limit"), hi(*this, "hi", hi, "1", "upper limit") {
    if (!(lo < hi)) throw ModelError("Saturation '" + this->name() + "': lo must be below hi");
  }
  std::string type_name() const override { return "control.Saturation"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const {
    const T& in = e(u.u);
    e[output] = e(y.y) - select(in > hi(), T(hi()), select(in < lo(), T(lo()), in));
  }

 private:
  Eq output = equation("output");
 public:
  Parameter lo, hi;
};

// Follows u with a slope limited to [-falling, rising]: dy/dt = clamp((u - y) / T_f, -falling, rising),
// T_f a small tracking time constant (an ideal limiter as a smooth-enough ODE).
class RateLimiter : public Atomic<RateLimiter> {
 public:
  RateLimiter(std::string name, double rising, double falling, double T_f = 1e-3, double y0 = 0.0)
      : Atomic(std::move(name)),
        rising(*this, "rising", rising, "1/s", "largest rising slope", Bounds::positive()),
        falling(*this, "falling", falling, "1/s", "largest falling slope (magnitude)", Bounds::positive()),
        T_f(*this, "T_f", T_f, "s", "tracking time constant", Bounds::positive()),
        y_start(*this, "y_start", y0, "1", "initial output") {}
  std::string type_name() const override { return "control.RateLimiter"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const {
    const T slope = (e(u.u) - e(y.y)) / T_f();
    const T limited = select(slope > rising(), T(rising()), select(slope < -falling(), T(-falling()), slope));
    e[rate] = e.der(y.y) - limited;
  }
  void start(double* x, double*) const override { x[y.y.index] = y_start(); }

 private:
  Eq rate = equation("rate");
 public:
  Parameter rising, falling, T_f, y_start;
};

}  // namespace fchps::control
