// Rotational elements on one shaft speed: inertia, fixed, torque source,
// viscous damper. Torques are positive into the component, so on a shared
// flange J dw/dt = sum of the torques the other components deliver.
#pragma once

#include "fchps/components/rotational/flange.hpp"

namespace fchps::rotational {

// J dw/dt = flange.tau.
class Inertia : public Atomic<Inertia> {
 public:
  Inertia(std::string name, double kg_m2, double w0 = 0.0)
      : Atomic(std::move(name)),
        J(*this, "J", kg_m2, "kg.m2", "moment of inertia", Bounds::positive()),
        w_start(*this, "w_start", w0, "rad/s", "initial speed") {}
  std::string type_name() const override { return "rotational.Inertia"; }
  Flange flange{*this, "flange"};
  Var w = variable("w", {.unit = "rad/s", .nominal = 100.0});
  template <class T> void equations(Local<T>& e) const {
    e[speed] = e(w) - e(flange.w);
    e[newton] = J() * e.der(w) - e(flange.tau);
  }
  void start(double* x, double*) const override { x[w.index] = w_start(); }

 private:
  Eq speed = equation("speed"), newton = equation("newton");
 public:
  Parameter J, w_start;
};

// A shaft held still: w = 0, whatever torque it takes.
class Fixed : public Atomic<Fixed> {
 public:
  explicit Fixed(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "rotational.Fixed"; }
  Flange flange{*this, "flange"};
  template <class T> void equations(Local<T>& e) const { e[still] = e(flange.w); }

 private:
  Eq still = equation("still");
};

// Applies the torque tau (signal input, N m) to the shaft it drives.
class TorqueSource : public Atomic<TorqueSource> {
 public:
  explicit TorqueSource(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "rotational.TorqueSource"; }
  Flange flange{*this, "flange"};
  RealInput tau{*this, "tau"};
  template <class T> void equations(Local<T>& e) const { e[drive] = e(flange.tau) + e(tau.u); }

 private:
  Eq drive = equation("drive");
};

// Viscous friction to ground: absorbs tau = d w.
class Damper : public Atomic<Damper> {
 public:
  Damper(std::string name, double d) : Atomic(std::move(name)), d(*this, "d", d, "N.m.s/rad", "damping", Bounds::non_negative()) {}
  std::string type_name() const override { return "rotational.Damper"; }
  Flange flange{*this, "flange"};
  template <class T> void equations(Local<T>& e) const { e[friction] = e(flange.tau) - d() * e(flange.w); }

 private:
  Eq friction = equation("friction");
 public:
  Parameter d;
};

}  // namespace fchps::rotational
