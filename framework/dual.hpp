// Forward-mode dual numbers with N derivative lanes (a fixed-size Jet).
//
// One evaluation of a residual on Dual<N> yields N directional derivatives.
// The assembly seeds each lane with one colour group of Jacobian columns
// (Curtis-Powell-Reid), so a component with K colours costs ceil(K/N)
// evaluations, whatever its number of local unknowns. Fixed size keeps the
// hot path free of allocation.
//
// The value type T is double for Jacobians. Nested, Dual<N, Dual<M>> gives
// mixed second derivatives: the EKF's Jacobian F = dphi/dx (N lanes) of a
// model whose parameters carry M lanes, so that the filter's estimate can be
// differentiated with respect to the parameters through its gain
// (systems: the Table 2 sensitivities).
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

namespace fchps {

template <int N, class T = double>
struct Dual {
  T v = T(0.0);
  std::array<T, N> d{};

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: constants promote implicitly
  // A value of the inner type promotes too (nested duals: a parameter times a state).
  template <class V, std::enable_if_t<!std::is_same_v<T, double> && std::is_same_v<V, T>, int> = 0>
  Dual(const V& value) : v(value) {}  // NOLINT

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
    const T inv = T(1.0) / b.v;
    r.v = a.v * inv;
    for (int k = 0; k < N; ++k) r.d[k] = (a.d[k] - r.v * b.d[k]) * inv;
    return r;
  }
  // A plain operand (double, or the value type of a nested dual) scales or
  // shifts the value and the lanes directly instead of being promoted to a
  // dual with zero lanes: the same results, half the multiplies.
  template <class V>
  static constexpr bool plain = std::is_same_v<V, double> || std::is_same_v<V, T>;
  template <class V, std::enable_if_t<plain<V>, int> = 0>
  friend Dual operator*(const Dual& a, const V& b) {
    Dual r;
    r.v = a.v * b;
    for (int k = 0; k < N; ++k) r.d[k] = a.d[k] * b;
    return r;
  }
  template <class V, std::enable_if_t<plain<V>, int> = 0>
  friend Dual operator*(const V& b, const Dual& a) {
    Dual r;
    r.v = b * a.v;
    for (int k = 0; k < N; ++k) r.d[k] = b * a.d[k];
    return r;
  }
  template <class V, std::enable_if_t<plain<V>, int> = 0>
  friend Dual operator/(const Dual& a, const V& b) {
    Dual r;
    const V inv = V(1.0) / b;
    r.v = a.v * inv;
    for (int k = 0; k < N; ++k) r.d[k] = a.d[k] * inv;
    return r;
  }
  template <class V, std::enable_if_t<plain<V>, int> = 0>
  friend Dual operator/(const V& a, const Dual& b) {
    Dual r;
    const T inv = T(1.0) / b.v;
    r.v = a * inv;
    for (int k = 0; k < N; ++k) r.d[k] = -(r.v * b.d[k]) * inv;
    return r;
  }
  template <class V, std::enable_if_t<plain<V>, int> = 0>
  friend Dual operator+(Dual a, const V& b) {
    a.v += b;
    return a;
  }
  template <class V, std::enable_if_t<plain<V>, int> = 0>
  friend Dual operator+(const V& b, Dual a) {
    a.v = b + a.v;
    return a;
  }
  template <class V, std::enable_if_t<plain<V>, int> = 0>
  friend Dual operator-(Dual a, const V& b) {
    a.v -= b;
    return a;
  }
  template <class V, std::enable_if_t<plain<V>, int> = 0>
  friend Dual operator-(const V& b, Dual a) {
    a.v = b - a.v;
    for (int k = 0; k < N; ++k) a.d[k] = -a.d[k];
    return a;
  }
  // Comparisons look at the value only: branches are allowed, but a branch
  // changes the sparsity pattern, so write it with fchps::select (scalar.hpp).
  friend bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
  friend bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
  friend bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }
  friend bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
  friend bool operator!=(const Dual& a, const Dual& b) { return a.v != b.v; }
};

namespace detail {
// Chain rule: f(a) with f'(a) = slope.
template <int N, class T>
Dual<N, T> chain(const Dual<N, T>& a, const T& value, const T& slope) {
  Dual<N, T> r;
  r.v = value;
  for (int k = 0; k < N; ++k) r.d[k] = slope * a.d[k];
  return r;
}
}  // namespace detail

// The elementary functions. `using std::f` lets the value's own overload be
// found whether T is double or itself a Dual.
template <int N, class T> Dual<N, T> exp(const Dual<N, T>& a) {
  using std::exp;
  const T e = exp(a.v);
  return detail::chain(a, e, e);
}
template <int N, class T> Dual<N, T> log(const Dual<N, T>& a) {
  using std::log;
  return detail::chain(a, T(log(a.v)), T(T(1.0) / a.v));
}
template <int N, class T> Dual<N, T> log10(const Dual<N, T>& a) {
  using std::log10;
  return detail::chain(a, T(log10(a.v)), T(T(1.0) / (a.v * std::log(10.0))));
}
template <int N, class T> Dual<N, T> sqrt(const Dual<N, T>& a) {
  using std::sqrt;
  const T s = sqrt(a.v);
  return detail::chain(a, s, T(T(0.5) / s));
}
template <int N, class T> Dual<N, T> sin(const Dual<N, T>& a) {
  using std::cos, std::sin;
  return detail::chain(a, T(sin(a.v)), T(cos(a.v)));
}
template <int N, class T> Dual<N, T> cos(const Dual<N, T>& a) {
  using std::cos, std::sin;
  return detail::chain(a, T(cos(a.v)), T(-sin(a.v)));
}
template <int N, class T> Dual<N, T> tan(const Dual<N, T>& a) {
  using std::tan;
  const T t = tan(a.v);
  return detail::chain(a, t, T(T(1.0) + t * t));
}
template <int N, class T> Dual<N, T> sinh(const Dual<N, T>& a) {
  using std::cosh, std::sinh;
  return detail::chain(a, T(sinh(a.v)), T(cosh(a.v)));
}
template <int N, class T> Dual<N, T> cosh(const Dual<N, T>& a) {
  using std::cosh, std::sinh;
  return detail::chain(a, T(cosh(a.v)), T(sinh(a.v)));
}
template <int N, class T> Dual<N, T> tanh(const Dual<N, T>& a) {
  using std::tanh;
  const T t = tanh(a.v);
  return detail::chain(a, t, T(T(1.0) - t * t));
}
template <int N, class T> Dual<N, T> atan(const Dual<N, T>& a) {
  using std::atan;
  return detail::chain(a, T(atan(a.v)), T(T(1.0) / (T(1.0) + a.v * a.v)));
}
template <int N, class T> Dual<N, T> asinh(const Dual<N, T>& a) {
  using std::asinh, std::sqrt;
  return detail::chain(a, T(asinh(a.v)), T(T(1.0) / sqrt(T(1.0) + a.v * a.v)));
}
template <int N, class T> Dual<N, T> abs(const Dual<N, T>& a) {
  using std::abs;
  return detail::chain(a, T(abs(a.v)), T(a.v < T(0.0) ? -1.0 : 1.0));
}
template <int N, class T> Dual<N, T> pow(const Dual<N, T>& a, double p) {
  using std::pow;
  const T v = T(pow(a.v, p));
  if constexpr (std::is_same_v<T, double>) {
    // p a^(p-1) = p v / a: one pow instead of two (pow dominates the P2D residual).
    if (a.v != 0.0 && p != 0.0) return detail::chain(a, v, p * v / a.v);
  }
  return detail::chain(a, v, p == 0.0 ? T(0.0) : T(p * pow(a.v, p - 1.0)));
}
// x^n for an integer n >= 0 by repeated squaring: a few multiplications
// where pow(x, 115.0) costs a library call.
inline double ipow(double x, unsigned n) {
  double r = 1.0;
  for (; n; n >>= 1, x *= x)
    if (n & 1u) r *= x;
  return r;
}
template <int N, class T> Dual<N, T> ipow(const Dual<N, T>& a, unsigned n) {
  if (n == 0) return Dual<N, T>(T(1.0));
  const T below = ipow(a.v, n - 1);  // a^(n-1)
  return detail::chain(a, T(below * a.v), T(static_cast<double>(n) * below));
}
template <int N, class T> Dual<N, T> pow(const Dual<N, T>& a, const Dual<N, T>& b) { return exp(b * log(a)); }
template <int N, class T> Dual<N, T> pow(double a, const Dual<N, T>& b) { return exp(b * std::log(a)); }
template <int N, class T> Dual<N, T> atan2(const Dual<N, T>& y, const Dual<N, T>& x) {
  using std::atan2;
  Dual<N, T> r;
  r.v = atan2(y.v, x.v);
  const T s = T(1.0) / (x.v * x.v + y.v * y.v);
  for (int k = 0; k < N; ++k) r.d[k] = (x.v * y.d[k] - y.v * x.d[k]) * s;
  return r;
}
template <int N, class T> Dual<N, T> min(const Dual<N, T>& a, const Dual<N, T>& b) { return b.v < a.v ? b : a; }
template <int N, class T> Dual<N, T> max(const Dual<N, T>& a, const Dual<N, T>& b) { return a.v < b.v ? b : a; }
template <int N, class T> bool isfinite(const Dual<N, T>& a) {
  using std::isfinite;
  if (!isfinite(a.v)) return false;
  for (const T& x : a.d)
    if (!isfinite(x)) return false;
  return true;
}

inline double value_of(double a) { return a; }
template <int N, class T> double value_of(const Dual<N, T>& a) { return value_of(a.v); }

}  // namespace fchps
