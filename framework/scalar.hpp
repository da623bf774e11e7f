// The scalar types a component's residual is instantiated on, and the few
// helpers that make one templated residual work for all of them.
#pragma once

#include <cmath>

#include "fchps/framework/dual.hpp"
#include "fchps/framework/tracer.hpp"

namespace fchps {

// Derivative lanes per AD sweep. 8 doubles = one cache line of derivatives;
// a component with more colours than this runs several sweeps.
inline constexpr int kLanes = 8;
using Jet = Dual<kLanes>;

// Make the <cmath> overloads visible next to the Dual/Tracer ones, so that
// component code (inside namespace fchps) can call exp(x) for any scalar.
using std::abs;
using std::asinh;
using std::atan;
using std::atan2;
using std::cos;
using std::cosh;
using std::exp;
using std::log;
using std::log10;
using std::max;
using std::min;
using std::pow;
using std::sin;
using std::sinh;
using std::sqrt;
using std::tan;
using std::tanh;


// A branch whose both sides stay in the sparsity pattern: on Tracer the
// result depends on both a and b, so the pattern is the union of all modes
// (IDA + KLU need one fixed pattern for the whole run).
template <class T>
T select(bool condition, const T& a, const T& b) {
  return condition ? a : b;
}
inline Tracer select(bool condition, const Tracer& a, const Tracer& b) {
  return Tracer::merge(condition ? a.v : b.v, a, b);
}

// sqrt(x) regularised near zero so that its derivative stays finite:
// behaves as sqrt(|x|)*sign(x) for |x| >> delta.
template <class T>
T regularized_sqrt(const T& x, double delta) {
  return x / pow(x * x + delta * delta, 0.25);
}

}  // namespace fchps
