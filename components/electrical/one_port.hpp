// The base of a two-pin electrical component (Modelica's OnePort): pins p
// and n, declared first, and the current balance p.i + n.i = 0, the first
// equation, written by the base. A component derives from OnePort<Derived>
// instead of Atomic<Derived> and writes only its own law in
// `template <class T> void equations(Local<T>&) const`, using across(e)
// (v = p.v - n.v) and through(e) (i = p.i, flowing into p, through the
// component and out of n). The flattened equations are those of the
// hand-written form: the same variables and equations in the same order.
#pragma once

#include "fchps/components/electrical/pin.hpp"

namespace fchps::electrical {

template <class Derived>
class OnePort : public AtomicComponent {
 public:
  explicit OnePort(std::string name) : AtomicComponent(std::move(name)) {}
  Pin p{*this, "p"}, n{*this, "n"};

  void residual(Local<double>& e) const final { evaluate(e); }
  void residual(Local<Jet>& e) const final { evaluate(e); }
  void residual(Local<Tracer>& e) const final { evaluate(e); }

 protected:
  // The voltage across, p.v - n.v, and the current through, p.i.
  template <class T> T across(const Local<T>& e) const { return e(p.v) - e(n.v); }
  template <class T> const T& through(const Local<T>& e) const { return e(p.i); }
  // The current balance's entries, for a hand-written Jacobian.
  void current_balance_jacobian(JacobianWriter& J) const {
    J.add(current_balance, p.i, 1.0);
    J.add(current_balance, n.i, 1.0);
  }
  Eq current_balance = equation("current_balance");

 private:
  template <class T> void evaluate(Local<T>& e) const {
    e[current_balance] = e(p.i) + e(n.i);
    static_cast<const Derived&>(*this).template equations<T>(e);
  }
};

}  // namespace fchps::electrical
