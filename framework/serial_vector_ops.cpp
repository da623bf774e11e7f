#include "fchps/framework/serial_vector_ops.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace fchps {

namespace {

// Element-wise kernels come in an AVX2 version and a baseline one, chosen
// once at load time by the processor (GCC's function multiversioning): twice
// the lanes where the machine has them, a portable binary everywhere. No FMA,
// so the arithmetic and results are the same in both. The weighted sum of
// squares is formed by partial sums, not in SUNDIALS' order: it then rounds
// differently (IDA's step choices move by round-off: sim1 3 361 -> 3 425
// steps), but a running sum waits on every addition (sim1's whole process
// 0.96x with partial sums).
#if defined(__x86_64__) && defined(__GLIBC__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define FCHPS_VECTOR_KERNEL __attribute__((target_clones("avx2", "default")))
#else
#define FCHPS_VECTOR_KERNEL
#endif

struct View {
  sunindextype n;
  double* d;
};
View view(N_Vector v) { return {NV_LENGTH_S(v), NV_DATA_S(v)}; }

// z = a x + b y. The special cases are SUNDIALS' own (they differ in
// rounding: c (x + y) is not c x + c y), and so is their order of tests.
FCHPS_VECTOR_KERNEL void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  double* zd = NV_DATA_S(z);  // may alias x or y: no restrict
  const double* xd = NV_DATA_S(x);
  const double* yd = NV_DATA_S(y);
  auto axpy = [n](double c, const double* u, double* w) {  // w += c u
    if (c == 1.0)
      for (sunindextype i = 0; i < n; ++i) w[i] += u[i];
    else if (c == -1.0)
      for (sunindextype i = 0; i < n; ++i) w[i] -= u[i];
    else
      for (sunindextype i = 0; i < n; ++i) w[i] += c * u[i];
  };
  if (b == 1.0 && z == y) return axpy(a, xd, NV_DATA_S(y));
  if (a == 1.0 && z == x) return axpy(b, yd, NV_DATA_S(x));
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  if ((a == 1.0 && b == -1.0) || (a == -1.0 && b == 1.0)) {
    const double* plus = a == 1.0 ? xd : yd;
    const double* minus = a == 1.0 ? yd : xd;
    for (sunindextype i = 0; i < n; ++i) zd[i] = plus[i] - minus[i];
    return;
  }
  if (a == 1.0 || b == 1.0) {  // c u + w
    const double c = a == 1.0 ? b : a;
    const double* u = a == 1.0 ? yd : xd;
    const double* w = a == 1.0 ? xd : yd;
    for (sunindextype i = 0; i < n; ++i) zd[i] = (c * u[i]) + w[i];
    return;
  }
  if (a == -1.0 || b == -1.0) {  // c u - w
    const double c = a == -1.0 ? b : a;
    const double* u = a == -1.0 ? yd : xd;
    const double* w = a == -1.0 ? xd : yd;
    for (sunindextype i = 0; i < n; ++i) zd[i] = (c * u[i]) - w[i];
    return;
  }
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
}

// z = c x.
FCHPS_VECTOR_KERNEL void scale(double c, N_Vector x, N_Vector z) {
  const auto [n, xd] = view(x);
  double* zd = NV_DATA_S(z);
  if (z == x) {
    for (sunindextype i = 0; i < n; ++i) xd[i] *= c;
  } else if (c == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

// z = sum_k c_k X_k, element by element in one pass. SUNDIALS' generic
// N_VLinearCombination (the serial vectors' own fused kernel is off) makes
// nvec passes instead: z = c_0 X_0 by the scaling, then z += c_k X_k by
// the linear sum for k = 1, 2, ...; per element those are the same products
// and sums in the same order as here (a coefficient of 1 or -1 changes no
// bits), so the results are the same. The number of vectors is a template
// argument so that the element loop vectorises.
template <int N>
[[gnu::always_inline]] inline void combine(const double* c, const N_Vector* X, double* zd, sunindextype n) {
  const double* x[N];
  double k[N];
  for (int j = 0; j < N; ++j) x[j] = NV_DATA_S(X[j]), k[j] = c[j];
  for (sunindextype i = 0; i < n; ++i) {
    double sum = k[0] * x[0][i];
    for (int j = 1; j < N; ++j) sum += k[j] * x[j][i];
    zd[i] = sum;
  }
}
FCHPS_VECTOR_KERNEL int linear_combination(int nvec, double* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  bool z_read_later = false;  // then the passes see z's new values: keep them
  for (int j = 1; j < nvec; ++j) z_read_later |= X[j] == z;
  const sunindextype n = NV_LENGTH_S(z);
  double* zd = NV_DATA_S(z);
  if (!z_read_later) switch (nvec) {
      case 1: return combine<1>(c, X, zd, n), 0;
      case 2: return combine<2>(c, X, zd, n), 0;
      case 3: return combine<3>(c, X, zd, n), 0;
      case 4: return combine<4>(c, X, zd, n), 0;
      case 5: return combine<5>(c, X, zd, n), 0;
      case 6: return combine<6>(c, X, zd, n), 0;
      default: break;
    }
  scale(c[0], X[0], z);
  for (int j = 1; j < nvec; ++j) linear_sum(c[j], X[j], 1.0, z, z);
  return 0;
}

// sum (x_i w_i)^2 by eight partial sums (element i into sum i mod 8),
// added pairwise at the end: independent additions that vectorise, where
// one running sum waits on each addition's latency.
FCHPS_VECTOR_KERNEL double weighted_square_sum(N_Vector x, N_Vector w) {
  const auto [n, xd] = view(x);
  const double* wd = NV_DATA_S(w);
  double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  sunindextype i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) {
      const double p = xd[i + j] * wd[i + j];
      s[j] += p * p;
    }
  for (int j = 0; i < n; ++i, ++j) {
    const double p = xd[i] * wd[i];
    s[j] += p * p;
  }
  return ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]));
}
double weighted_square_sum_masked(N_Vector x, N_Vector w, N_Vector id) {
  const auto [n, xd] = view(x);
  const double* wd = NV_DATA_S(w);
  const double* idd = NV_DATA_S(id);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i)
    if (idd[i] > 0.0) {
      const double p = xd[i] * wd[i];
      sum += p * p;
    }
  return sum;
}
double root_of_mean(double sum, sunindextype n) {
  const double mean = sum / n;
  return mean <= 0.0 ? 0.0 : std::sqrt(mean);
}
double wrms_norm(N_Vector x, N_Vector w) { return root_of_mean(weighted_square_sum(x, w), NV_LENGTH_S(x)); }
double wrms_norm_masked(N_Vector x, N_Vector w, N_Vector id) {
  return root_of_mean(weighted_square_sum_masked(x, w, id), NV_LENGTH_S(x));
}

// The element-wise rest of IDA's per-step work (the error weights, the predictor's reset).
template <class Op>
void map(N_Vector x, N_Vector z, Op op) {  // z_i = op(x_i)
  const auto [n, xd] = view(x);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = op(xd[i]);
}
template <class Op>
void map(N_Vector x, N_Vector y, N_Vector z, Op op) {  // z_i = op(x_i, y_i)
  const auto [n, xd] = view(x);
  const double* yd = NV_DATA_S(y);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = op(xd[i], yd[i]);
}
FCHPS_VECTOR_KERNEL void constant(double c, N_Vector z) {
  const auto [n, zd] = view(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}
FCHPS_VECTOR_KERNEL void absolute(N_Vector x, N_Vector z) { map(x, z, [](double v) { return std::fabs(v); }); }
FCHPS_VECTOR_KERNEL void inverse(N_Vector x, N_Vector z) { map(x, z, [](double v) { return 1.0 / v; }); }
FCHPS_VECTOR_KERNEL void product(N_Vector x, N_Vector y, N_Vector z) { map(x, y, z, [](double a, double b) { return a * b; }); }
FCHPS_VECTOR_KERNEL void quotient(N_Vector x, N_Vector y, N_Vector z) { map(x, y, z, [](double a, double b) { return a / b; }); }
double minimum(N_Vector x) {
  const auto [n, xd] = view(x);
  double m = xd[0];
  for (sunindextype i = 1; i < n; ++i)
    if (xd[i] < m) m = xd[i];
  return m;
}

}  // namespace

// A NaN or an infinity has all its exponent bits set, and only then does
// adding one unit of the exponent carry into the sign bit: ANDs, adds and
// ORs of 64-bit integers, which every x86-64 vectorises.
FCHPS_VECTOR_KERNEL bool all_finite(const double* x, long n) {
  constexpr std::uint64_t exponent = 0x7ff0000000000000ULL, exponent_unit = 0x0010000000000000ULL;
  std::uint64_t carried = 0;
  for (long i = 0; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, x + i, sizeof bits);
    carried |= (bits & exponent) + exponent_unit;
  }
  return (carried >> 63) == 0;
}

// IDA's error weights for a scalar rtol and a vector atol (the header says more).
FCHPS_VECTOR_KERNEL bool error_weights(double rtol, N_Vector y, N_Vector atol, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(y);
  const double* yd = NV_DATA_S(y);
  const double* ad = NV_DATA_S(atol);
  double* wd = NV_DATA_S(w);
  int positive = 1;  // as IDA's test, N_VMin(sum) <= 0: a NaN passes it
  for (sunindextype i = 0; i < n; ++i) {
    const double sum = (rtol * std::fabs(yd[i])) + ad[i];
    positive &= !(sum <= 0.0);
    wd[i] = 1.0 / sum;
  }
  return positive != 0;
}

// How many x[i] lie outside [lo[i], hi[i]] (a NaN counts): compares to
// masks, which need AVX to vectorise without trapping on a NaN.
FCHPS_VECTOR_KERNEL long count_outside(const double* x, const double* lo, const double* hi, long n) {
  long outside = 0;
  for (long i = 0; i < n; ++i) {
    const long inside = (x[i] >= lo[i]) & (x[i] <= hi[i]);
    outside += 1 - inside;
  }
  return outside;
}

void install_fast_serial_ops(N_Vector v) {
  v->ops->nvconst = constant;
  v->ops->nvabs = absolute;
  v->ops->nvinv = inverse;
  v->ops->nvprod = product;
  v->ops->nvdiv = quotient;
  v->ops->nvmin = minimum;
  v->ops->nvlinearsum = linear_sum;
  v->ops->nvscale = scale;
  v->ops->nvlinearcombination = linear_combination;
  v->ops->nvwrmsnorm = wrms_norm;
  v->ops->nvwrmsnormmask = wrms_norm_masked;
  v->ops->nvwsqrsumlocal = weighted_square_sum;
  v->ops->nvwsqrsummasklocal = weighted_square_sum_masked;
}

}  // namespace fchps
