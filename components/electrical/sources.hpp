// Ideal voltage and current sources, constant or driven by a signal.
#pragma once

#include "fchps/components/electrical/pin.hpp"

namespace fchps::electrical {

// p.v - n.v = V; the current through it is whatever the network draws.
class ConstantVoltage : public Atomic<ConstantVoltage> {
 public:
  ConstantVoltage(std::string name, double volt) : Atomic(std::move(name)), V(*this, "V", volt, "V", "source voltage") {}
  std::string type_name() const override { return "electrical.ConstantVoltage"; }
  Pin p{*this, "p"}, n{*this, "n"};
  template <class T> void equations(Local<T>& e) const {
    e[current_balance] = e(p.i) + e(n.i);
    e[voltage] = e(p.v) - e(n.v) - V();
  }

 private:
  Eq current_balance = equation("current_balance"), voltage = equation("voltage");
 public:
  Parameter V;
};

// p.v - n.v = v (signal input, volts).
class SignalVoltage : public Atomic<SignalVoltage> {
 public:
  explicit SignalVoltage(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "electrical.SignalVoltage"; }
  Pin p{*this, "p"}, n{*this, "n"};
  RealInput v{*this, "v"};
  template <class T> void equations(Local<T>& e) const {
    e[current_balance] = e(p.i) + e(n.i);
    e[voltage] = e(p.v) - e(n.v) - e(v.u);
  }

 private:
  Eq current_balance = equation("current_balance"), voltage = equation("voltage");
};

// Drives the current I from p through the source to n (p.i = I).
class ConstantCurrent : public Atomic<ConstantCurrent> {
 public:
  ConstantCurrent(std::string name, double ampere) : Atomic(std::move(name)), I(*this, "I", ampere, "A", "source current") {}
  std::string type_name() const override { return "electrical.ConstantCurrent"; }
  Pin p{*this, "p"}, n{*this, "n"};
  template <class T> void equations(Local<T>& e) const {
    e[current_balance] = e(p.i) + e(n.i);
    e[current] = e(p.i) - I();
  }

 private:
  Eq current_balance = equation("current_balance"), current = equation("current");
 public:
  Parameter I;
};

}  // namespace fchps::electrical

namespace fchps::electrical {

// Drives the current i (signal input, amperes) from p through the source to n.
class SignalCurrent : public Atomic<SignalCurrent> {
 public:
  explicit SignalCurrent(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "electrical.SignalCurrent"; }
  Pin p{*this, "p"}, n{*this, "n"};
  RealInput i{*this, "i"};
  template <class T> void equations(Local<T>& e) const {
    e[current_balance] = e(p.i) + e(n.i);
    e[current] = e(p.i) - e(i.u);
  }

 private:
  Eq current_balance = equation("current_balance"), current = equation("current");
};

}  // namespace fchps::electrical
