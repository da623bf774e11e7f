// Time profiles: piecewise-constant and piecewise-linear, inline or read
// from a two-column CSV file (time in s, value). Breakpoints are time
// events, so the solver stops on each and never steps over a jump or kink.
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fchps/framework/model.hpp"

namespace fchps::control {

// Reads "t,value" rows; '#' comments and one non-numeric header line are allowed.
inline std::pair<std::vector<double>, std::vector<double>> read_profile_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ModelError("profile file '" + path + "' cannot be opened");
  std::vector<double> t, v;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ';', ',');
    std::istringstream row(line);
    std::string a, b;
    std::getline(row, a, ',');
    std::getline(row, b, ',');
    try {
      std::size_t used_a = 0, used_b = 0;
      const double ta = std::stod(a, &used_a), vb = std::stod(b, &used_b);
      t.push_back(ta);
      v.push_back(vb);
    } catch (const std::exception&) {
      if (number == 1 && t.empty()) continue;  // a header
      throw ModelError("profile file '" + path + "', line " + std::to_string(number) + ": expected 'time,value', got '" +
                       line + "'");
    }
  }
  return {t, v};
}

// What both profiles share: the (t, v) table, its breakpoints as time
// events and the current segment as a discrete state. Derived writes its
// equations from segment k.
template <class Derived>
class Profile : public Atomic<Derived> {
 public:
  static std::unique_ptr<Derived> from_csv(std::string name, const std::string& path) {
    auto [t, v] = read_profile_csv(path);
    return std::make_unique<Derived>(std::move(name), std::move(t), std::move(v));
  }
  RealOutput y{*this, "y"};
  std::vector<double> time_events(double, double) const override { return t_; }
  void on_event(EventContext& ctx) const override { ctx.set(k, segment(ctx.t)); }
  void reset(double t0, double* d) const override { d[k.index] = segment(t0); }

 protected:
  Profile(std::string name, std::vector<double> t, std::vector<double> v, std::string unit)
      : Atomic<Derived>(std::move(name)), t_(std::move(t)), v_(std::move(v)) {
    this->set_unit(y.y, std::move(unit));
    if (t_.empty() || t_.size() != v_.size())
      throw ModelError("profile '" + this->name() + "' needs equally many times and values (at least one)");
    for (std::size_t i = 1; i < t_.size(); ++i)
      if (!(t_[i] > t_[i - 1])) throw ModelError("profile '" + this->name() + "': times must increase strictly");
  }
  // Segment of time t: last k with t_k <= t, or 0 before the first breakpoint.
  double segment(double t) const {
    const double eps = 1e-12 * std::max(1.0, std::abs(t));
    const auto it = std::upper_bound(t_.begin(), t_.end(), t + eps);
    return it == t_.begin() ? 0.0 : static_cast<double>(it - t_.begin() - 1);
  }
  std::vector<double> t_, v_;
  Eq output = this->equation("output");
  Discrete k = this->discrete("segment", 0.0);
};

// y = v_k on [t_k, t_(k+1)); v_0 before t_0.
class PiecewiseConstant : public Profile<PiecewiseConstant> {
 public:
  PiecewiseConstant(std::string name, std::vector<double> times, std::vector<double> values, std::string unit = "1")
      : Profile(std::move(name), std::move(times), std::move(values), std::move(unit)) {}
  std::string type_name() const override { return "control.PiecewiseConstant"; }
  template <class T> void equations(Local<T>& e) const { e[output] = e(y.y) - v_[static_cast<std::size_t>(e(k))]; }
};

// Linear between (t_k, v_k); constant before t_0 and after the last point.
class PiecewiseLinear : public Profile<PiecewiseLinear> {
 public:
  PiecewiseLinear(std::string name, std::vector<double> times, std::vector<double> values, std::string unit = "1")
      : Profile(std::move(name), std::move(times), std::move(values), std::move(unit)) {}
  std::string type_name() const override { return "control.PiecewiseLinear"; }
  template <class T> void equations(Local<T>& e) const {
    const auto s = static_cast<std::size_t>(e(k));
    const bool before = value_of(e.t) < t_.front() || t_.size() == 1;
    if (before || s + 1 >= t_.size()) {
      e[output] = e(y.y) - (before ? v_.front() : v_.back());
    } else {
      const double slope = (v_[s + 1] - v_[s]) / (t_[s + 1] - t_[s]);
      e[output] = e(y.y) - (v_[s] + slope * (e.t - t_[s]));
    }
  }
};

}  // namespace fchps::control
