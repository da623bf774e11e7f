// Continuous-time linear blocks and the continuous PI controller.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::control {

// dy/dt = k u, y(t0) = y_start; y in `unit` (u's unit times s for k = 1).
class Integrator : public Atomic<Integrator> {
 public:
  Integrator(std::string name, double k = 1.0, double y0 = 0.0, std::string unit = "1")
      : Atomic(std::move(name)), k(*this, "k", k, "1", "gain"), y_start(*this, "y_start", y0, "1", "initial output") {
    set_unit(y.y, std::move(unit));
  }
  std::string type_name() const override { return "control.Integrator"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const { e[integral] = e.der(y.y) - k() * e(u.u); }
  void start(double* x, double*) const override { x[y.y.index] = y_start(); }

 private:
  Eq integral = equation("integral");
 public:
  Parameter k, y_start;
};

// T dy/dt + y = k u.
class FirstOrderLag : public Atomic<FirstOrderLag> {
 public:
  FirstOrderLag(std::string name, double k, double T, double y0 = 0.0)
      : Atomic(std::move(name)),
        k(*this, "k", k, "1", "static gain"),
        T(*this, "T", T, "s", "time constant", Bounds::positive()),
        y_start(*this, "y_start", y0, "1", "initial output") {}
  std::string type_name() const override { return "control.FirstOrderLag"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class S> void equations(Local<S>& e) const { e[lag] = T() * e.der(y.y) + e(y.y) - k() * e(u.u); }
  void start(double* x, double*) const override { x[y.y.index] = y_start(); }

 private:
  Eq lag = equation("lag");
 public:
  Parameter k, T, y_start;
};

// u = clamp(Kp e + I, u_min, u_max), e = reference - measurement, with
// back-calculation anti-windup (Astrom & Hagglund):
//   dI/dt = Ki e + (u - (Kp e + I)) / T_t,   T_t = tracking time;
// T_t = 0 (the default) means Kp / Ki (1 s for Kp <= 0), evaluated with the
// gains as they are when the run starts, so a file may set Kp and Ki alone.
class PI : public Atomic<PI> {
 public:
  PI(std::string name, double kp, double ki, double u_min, double u_max, double t_t = 0.0, double i0 = 0.0)
      : Atomic(std::move(name)),
        Kp(*this, "Kp", kp, "1", "proportional gain"),
        Ki(*this, "Ki", ki, "1/s", "integral gain", Bounds::positive()),
        u_min(*this, "u_min", u_min, "1", "lower output limit"),
        u_max(*this, "u_max", u_max, "1", "upper output limit"),
        T_t(*this, "T_t", t_t, "s", "anti-windup tracking time (0: Kp / Ki)", Bounds::non_negative()),
        I_start(*this, "I_start", i0, "1", "initial integral part") {
    if (!(u_min < u_max)) throw ModelError("PI '" + this->name() + "': u_min must be below u_max");
  }
  std::string type_name() const override { return "control.PI"; }
  RealInput reference{*this, "reference"}, measurement{*this, "measurement"};
  RealOutput u{*this, "u"};
  Var I = variable("I", {.description = "integral part of the output"});

  template <class T> void equations(Local<T>& e) const {
    const T error = e(reference.u) - e(measurement.u);
    const T unclamped = Kp() * error + e(I);
    const T clamped = select(unclamped > u_max(), T(u_max()), select(unclamped < u_min(), T(u_min()), unclamped));
    e[output] = e(u.y) - clamped;
    e[integral] = e.der(I) - (Ki() * error + (clamped - unclamped) / tracking_time());
  }
  double tracking_time() const { return T_t() > 0 ? T_t() : (Kp() > 0 ? Kp() / Ki() : 1.0); }
  void start(double* x, double*) const override { x[I.index] = I_start(); }

 private:
  Eq output = equation("output"), integral = equation("integral");
 public:
  Parameter Kp, Ki, u_min, u_max, T_t, I_start;
};

}  // namespace fchps::control
