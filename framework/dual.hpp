// Forward-mode dual numbers with N derivative lanes (a fixed-size Jet).
//
// One evaluation of a residual on Dual<N> yields N directional derivatives.
// The assembly seeds each lane with one colour group of Jacobian columns
// (Curtis-Powell-Reid), so a component with K colours costs ceil(K/N)
// evaluations, whatever its number of local unknowns. Fixed size keeps the
// hot path free of allocation.
#pragma once

#include <array>
#include <cmath>

namespace fchps {

template <int N>
struct Dual {
  double v = 0.0;
  std::array<double, N> d{};

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: constants promote implicitly

  Dual& operator+=(const Dual& b) {
    v += b.v;
    for (int k = 0; k < N; ++k) d[k] += b.d[k];
    return *this;
  }
  Dual& operator-=(const Dual& b) {
    v -= b.v;
    for (int k = 0; k < N; ++k) d[k] -= b.d[k];
    return *this;
  }
  Dual& operator*=(const Dual& b) { return *this = *this * b; }
  Dual& operator/=(const Dual& b) { return *this = *this / b; }

  friend Dual operator+(Dual a, const Dual& b) { return a += b; }
  friend Dual operator-(Dual a, const Dual& b) { return a -= b; }
  friend Dual operator-(Dual a) {
    a.v = -a.v;
    for (int k = 0; k < N; ++k) a.d[k] = -a.d[k];
    return a;
  }
  friend Dual operator+(const Dual& a) { return a; }
  friend Dual operator*(const Dual& a, const Dual& b) {
    Dual r;
    r.v = a.v * b.v;
    for (int k = 0; k < N; ++k) r.d[k] = a.d[k] * b.v + a.v * b.d[k];
    return r;
  }
  friend Dual operator/(const Dual& a, const Dual& b) {
    Dual r;
    const double inv = 1.0 / b.v;
    r.v = a.v * inv;
    for (int k = 0; k < N; ++k) r.d[k] = (a.d[k] - r.v * b.d[k]) * inv;
    return r;
  }
  // Comparisons look at the value only: branches are allowed, but a branch
  // changes the sparsity pattern, so write it with fchps::select (scalar.hpp).
  friend bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
  friend bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
  friend bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }
  friend bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
};

namespace detail {
// Chain rule: f(a) with f'(a) = slope.
template <int N>
Dual<N> chain(const Dual<N>& a, double value, double slope) {
  Dual<N> r;
  r.v = value;
  for (int k = 0; k < N; ++k) r.d[k] = slope * a.d[k];
  return r;
}
}  // namespace detail

template <int N> Dual<N> exp(const Dual<N>& a) { const double e = std::exp(a.v); return detail::chain(a, e, e); }
template <int N> Dual<N> log(const Dual<N>& a) { return detail::chain(a, std::log(a.v), 1.0 / a.v); }
template <int N> Dual<N> log10(const Dual<N>& a) { return detail::chain(a, std::log10(a.v), 1.0 / (a.v * std::log(10.0))); }
template <int N> Dual<N> sqrt(const Dual<N>& a) { const double s = std::sqrt(a.v); return detail::chain(a, s, 0.5 / s); }
template <int N> Dual<N> sin(const Dual<N>& a) { return detail::chain(a, std::sin(a.v), std::cos(a.v)); }
template <int N> Dual<N> cos(const Dual<N>& a) { return detail::chain(a, std::cos(a.v), -std::sin(a.v)); }
template <int N> Dual<N> tan(const Dual<N>& a) { const double t = std::tan(a.v); return detail::chain(a, t, 1.0 + t * t); }
template <int N> Dual<N> sinh(const Dual<N>& a) { return detail::chain(a, std::sinh(a.v), std::cosh(a.v)); }
template <int N> Dual<N> cosh(const Dual<N>& a) { return detail::chain(a, std::cosh(a.v), std::sinh(a.v)); }
template <int N> Dual<N> tanh(const Dual<N>& a) { const double t = std::tanh(a.v); return detail::chain(a, t, 1.0 - t * t); }
template <int N> Dual<N> atan(const Dual<N>& a) { return detail::chain(a, std::atan(a.v), 1.0 / (1.0 + a.v * a.v)); }
template <int N> Dual<N> asinh(const Dual<N>& a) { return detail::chain(a, std::asinh(a.v), 1.0 / std::sqrt(1.0 + a.v * a.v)); }
template <int N> Dual<N> abs(const Dual<N>& a) { return detail::chain(a, std::abs(a.v), a.v < 0 ? -1.0 : 1.0); }
template <int N> Dual<N> pow(const Dual<N>& a, double p) {
  return detail::chain(a, std::pow(a.v, p), p == 0.0 ? 0.0 : p * std::pow(a.v, p - 1.0));
}
template <int N> Dual<N> pow(const Dual<N>& a, const Dual<N>& b) { return exp(b * log(a)); }
template <int N> Dual<N> pow(double a, const Dual<N>& b) { return exp(b * std::log(a)); }
template <int N> Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  Dual<N> r;
  r.v = std::atan2(y.v, x.v);
  const double s = 1.0 / (x.v * x.v + y.v * y.v);
  for (int k = 0; k < N; ++k) r.d[k] = (x.v * y.d[k] - y.v * x.d[k]) * s;
  return r;
}
template <int N> Dual<N> min(const Dual<N>& a, const Dual<N>& b) { return b.v < a.v ? b : a; }
template <int N> Dual<N> max(const Dual<N>& a, const Dual<N>& b) { return a.v < b.v ? b : a; }

template <int N> double value_of(const Dual<N>& a) { return a.v; }

}  // namespace fchps
