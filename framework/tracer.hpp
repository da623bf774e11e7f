// Sparsity tracer: a scalar that carries a value and the set of local
// unknowns it depends on. Running a component's residual once on Tracer
// gives its incidence (which equation touches which y and which y'), from
// the same code that computes the residual. Used at set-up only, so the
// std::vector here never reaches a hot path.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <vector>

namespace fchps {

struct Tracer {
  double v = 0.0;
  // Sorted local indices: k < n_local means y_k, k >= n_local means y'_(k-n).
  std::vector<int32_t> deps;

  Tracer() = default;
  Tracer(double value) : v(value) {}  // NOLINT: constants promote implicitly

  static Tracer merge(double value, const Tracer& a, const Tracer& b) {
    Tracer r(value);
    r.deps.reserve(a.deps.size() + b.deps.size());
    std::set_union(a.deps.begin(), a.deps.end(), b.deps.begin(), b.deps.end(),
                   std::back_inserter(r.deps));
    return r;
  }
  static Tracer keep(double value, const Tracer& a) {
    Tracer r = a;
    r.v = value;
    return r;
  }

  Tracer& operator+=(const Tracer& b) { return *this = merge(v + b.v, *this, b); }
  Tracer& operator-=(const Tracer& b) { return *this = merge(v - b.v, *this, b); }
  Tracer& operator*=(const Tracer& b) { return *this = merge(v * b.v, *this, b); }
  Tracer& operator/=(const Tracer& b) { return *this = merge(v / b.v, *this, b); }

  friend Tracer operator+(const Tracer& a, const Tracer& b) { return merge(a.v + b.v, a, b); }
  friend Tracer operator-(const Tracer& a, const Tracer& b) { return merge(a.v - b.v, a, b); }
  friend Tracer operator*(const Tracer& a, const Tracer& b) { return merge(a.v * b.v, a, b); }
  friend Tracer operator/(const Tracer& a, const Tracer& b) { return merge(a.v / b.v, a, b); }
  friend Tracer operator-(const Tracer& a) { return keep(-a.v, a); }
  friend Tracer operator+(const Tracer& a) { return a; }
  friend bool operator<(const Tracer& a, const Tracer& b) { return a.v < b.v; }
  friend bool operator>(const Tracer& a, const Tracer& b) { return a.v > b.v; }
  friend bool operator<=(const Tracer& a, const Tracer& b) { return a.v <= b.v; }
  friend bool operator>=(const Tracer& a, const Tracer& b) { return a.v >= b.v; }
  friend bool operator==(const Tracer& a, const Tracer& b) { return a.v == b.v; }
};

#define FCHPS_TRACER_UNARY(fn) \
  inline Tracer fn(const Tracer& a) { return Tracer::keep(std::fn(a.v), a); }
FCHPS_TRACER_UNARY(exp)
FCHPS_TRACER_UNARY(log)
FCHPS_TRACER_UNARY(log10)
FCHPS_TRACER_UNARY(sqrt)
FCHPS_TRACER_UNARY(sin)
FCHPS_TRACER_UNARY(cos)
FCHPS_TRACER_UNARY(tan)
FCHPS_TRACER_UNARY(sinh)
FCHPS_TRACER_UNARY(cosh)
FCHPS_TRACER_UNARY(tanh)
FCHPS_TRACER_UNARY(atan)
FCHPS_TRACER_UNARY(asinh)
FCHPS_TRACER_UNARY(abs)
#undef FCHPS_TRACER_UNARY

inline Tracer pow(const Tracer& a, double p) { return Tracer::keep(std::pow(a.v, p), a); }
inline Tracer ipow(const Tracer& a, unsigned n) { return Tracer::keep(std::pow(a.v, static_cast<double>(n)), a); }
inline Tracer pow(const Tracer& a, const Tracer& b) { return Tracer::merge(std::pow(a.v, b.v), a, b); }
inline Tracer pow(double a, const Tracer& b) { return Tracer::keep(std::pow(a, b.v), b); }
inline Tracer atan2(const Tracer& y, const Tracer& x) { return Tracer::merge(std::atan2(y.v, x.v), y, x); }
// min/max depend structurally on both arguments, whichever wins now.
inline Tracer min(const Tracer& a, const Tracer& b) { return Tracer::merge(std::min(a.v, b.v), a, b); }
inline Tracer max(const Tracer& a, const Tracer& b) { return Tracer::merge(std::max(a.v, b.v), a, b); }

inline double value_of(const Tracer& a) { return a.v; }

}  // namespace fchps
