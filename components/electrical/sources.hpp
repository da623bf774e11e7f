// Ideal voltage and current sources, constant or driven by a signal.
#pragma once

#include "fchps/components/electrical/one_port.hpp"

namespace fchps::electrical {

// p.v - n.v = V; the current through it is whatever the network draws.
class ConstantVoltage : public OnePort<ConstantVoltage> {
 public:
  ConstantVoltage(std::string name, double volt) : OnePort(std::move(name)), V(*this, "V", volt, "V", "source voltage") {}
  std::string type_name() const override { return "electrical.ConstantVoltage"; }
  template <class T> void equations(Local<T>& e) const { e[voltage] = across(e) - V(); }

 private:
  Eq voltage = equation("voltage");
 public:
  Parameter V;
};

// p.v - n.v = v (signal input, volts).
class SignalVoltage : public OnePort<SignalVoltage> {
 public:
  explicit SignalVoltage(std::string name) : OnePort(std::move(name)) {}
  std::string type_name() const override { return "electrical.SignalVoltage"; }
  RealInput v{*this, "v", "V"};
  template <class T> void equations(Local<T>& e) const { e[voltage] = across(e) - e(v.u); }

 private:
  Eq voltage = equation("voltage");
};

// Drives the current I from p through the source to n (p.i = I).
class ConstantCurrent : public OnePort<ConstantCurrent> {
 public:
  ConstantCurrent(std::string name, double ampere) : OnePort(std::move(name)), I(*this, "I", ampere, "A", "source current") {}
  std::string type_name() const override { return "electrical.ConstantCurrent"; }
  template <class T> void equations(Local<T>& e) const { e[current] = through(e) - I(); }

 private:
  Eq current = equation("current");
 public:
  Parameter I;
};

}  // namespace fchps::electrical

namespace fchps::electrical {

// Drives the current i (signal input, amperes) from p through the source to n.
class SignalCurrent : public OnePort<SignalCurrent> {
 public:
  explicit SignalCurrent(std::string name) : OnePort(std::move(name)) {}
  std::string type_name() const override { return "electrical.SignalCurrent"; }
  RealInput i{*this, "i", "A"};
  template <class T> void equations(Local<T>& e) const { e[current] = through(e) - e(i.u); }

 private:
  Eq current = equation("current");
};

}  // namespace fchps::electrical
