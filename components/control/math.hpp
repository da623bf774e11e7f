// Static signal blocks: gain, sum, product, a function given as a generic
// lambda, and a 1-D lookup table. Their inputs accept any unit; the unit of
// the output is an argument ("1" if not given), as a block cannot know it.
#pragma once

#include <algorithm>
#include <memory>
#include <vector>

#include "fchps/framework/model.hpp"
#include "fchps/framework/text.hpp"

namespace fchps::control {

// y = k u
class Gain : public Atomic<Gain> {
 public:
  Gain(std::string name, double k, std::string unit = "1") : Atomic(std::move(name)), k(*this, "k", k, "1", "gain") {
    set_unit(y.y, std::move(unit));
  }
  std::string type_name() const override { return "control.Gain"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const { e[output] = e(y.y) - k() * e(u.u); }

 private:
  Eq output = equation("output");
 public:
  Parameter k;
};

// y = sum_k sign_k u_k, inputs u0, u1, ... (signs +1/-1, e.g. {+1, -1} for an error).
class Sum : public Atomic<Sum> {
 public:
  Sum(std::string name, std::vector<double> signs, std::string unit = "1")
      : Atomic(std::move(name)), signs_(std::move(signs)) {
    set_unit(y.y, std::move(unit));
    if (signs_.empty()) throw ModelError("Sum '" + this->name() + "' needs at least one input");
    for (std::size_t k = 0; k < signs_.size(); ++k)
      inputs_.push_back(std::make_unique<RealInput>(*this, numbered("u", k)));
  }
  std::string type_name() const override { return "control.Sum"; }
  RealInput& u(int k) const { return *inputs_.at(k); }
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const {
    T sum = -e(y.y);
    for (std::size_t k = 0; k < signs_.size(); ++k) sum += signs_[k] * e(inputs_[k]->u);
    e[output] = sum;
  }

 private:
  std::vector<double> signs_;
  std::vector<std::unique_ptr<RealInput>> inputs_;
  Eq output = equation("output");
};

// y = u1 u2
class Product : public Atomic<Product> {
 public:
  explicit Product(std::string name, std::string unit = "1") : Atomic(std::move(name)) { set_unit(y.y, std::move(unit)); }
  std::string type_name() const override { return "control.Product"; }
  RealInput u1{*this, "u1"}, u2{*this, "u2"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const { e[output] = e(y.y) - e(u1.u) * e(u2.u); }

 private:
  Eq output = equation("output");
};

// y = f(u) for a generic lambda [](auto u) { ... }, so that it runs on
// every scalar type and its derivative comes from AD.
template <class F>
class StaticFunction : public Atomic<StaticFunction<F>> {
  using Base = Atomic<StaticFunction<F>>;

 public:
  StaticFunction(std::string name, F f, std::string unit = "1") : Base(std::move(name)), f_(std::move(f)) {
    this->set_unit(y.y, std::move(unit));
  }
  std::string type_name() const override { return "control.StaticFunction"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const { e[output] = e(y.y) - f_(e(u.u)); }

 private:
  F f_;
  Eq output = this->equation("output");
};

// Named functions for StaticFunction, for model files (which cannot give code).
struct Square {
  template <class T> T operator()(const T& u) const { return u * u; }
};
struct SquaredDeviation {
  double reference = 0.0;
  template <class T> T operator()(const T& u) const { return (u - reference) * (u - reference); }
};

// y = table(u), linear between breakpoints, held constant beyond the ends.
class Table : public Atomic<Table> {
 public:
  Table(std::string name, std::vector<double> x, std::vector<double> y, std::string unit = "1")
      : Atomic(std::move(name)), x_(std::move(x)), y_(std::move(y)) {
    set_unit(this->y.y, std::move(unit));
    if (x_.size() < 2 || x_.size() != y_.size())
      throw ModelError("Table '" + this->name() + "' needs at least two (x, y) pairs of equal length");
    for (std::size_t k = 1; k < x_.size(); ++k)
      if (!(x_[k] > x_[k - 1])) throw ModelError("Table '" + this->name() + "': x must increase strictly");
  }
  std::string type_name() const override { return "control.Table"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const { e[output] = e(y.y) - lookup(e(u.u)); }

  template <class T> T lookup(const T& u) const {
    const double v = value_of(u);
    if (v <= x_.front()) return T(y_.front()) + 0.0 * u;  // 0 * u keeps u in the pattern
    if (v >= x_.back()) return T(y_.back()) + 0.0 * u;
    const std::size_t k = std::upper_bound(x_.begin(), x_.end(), v) - x_.begin() - 1;
    const double slope = (y_[k + 1] - y_[k]) / (x_[k + 1] - x_[k]);
    return y_[k] + slope * (u - x_[k]);
  }

 private:
  std::vector<double> x_, y_;
  Eq output = equation("output");
};

}  // namespace fchps::control
