// The compiled serial vector kernels (framework/serial_vector_ops.cpp)
// against SUNDIALS' own serial kernels, bit for bit: every special case of
// the linear sum (coefficients 1, -1, equal, opposite, general) with every
// aliasing of the output, the linear combinations of 1 to 7 vectors (against
// SUNDIALS' generic passes) with each aliasing, the scalings, the masked
// weighted RMS norm and the element-wise operations; the plain norm (partial
// sums) to round-off, on a length that leaves a remainder.
#include <gtest/gtest.h>

#include <sundials/sundials_context.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <iterator>
#include <limits>
#include <random>
#include <vector>

#include "fchps/framework/serial_vector_ops.hpp"

namespace fchps {
namespace {

class SerialVectorOps : public ::testing::Test {
 protected:
  static constexpr sunindextype n = 37;  // odd: the vectorised loops' remainders run too
  void SetUp() override {
    ASSERT_EQ(SUNContext_Create(nullptr, &ctx), 0);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (auto& v : data)
      for (sunindextype i = 0; i < n; ++i) v.push_back(u(rng) * std::pow(10.0, (i % 7) - 3));
    for (sunindextype i = 0; i < n; ++i) mask.push_back(i % 3 == 0 ? 0.0 : 1.0);
  }
  void TearDown() override { SUNContext_Free(&ctx); }
  // Fresh copies of the three operands, with the fast kernels or with SUNDIALS' own.
  std::vector<N_Vector> operands(bool fast) {
    std::vector<N_Vector> v;
    for (const auto& d : data) {
      N_Vector x = N_VNew_Serial(n, ctx);
      std::memcpy(NV_DATA_S(x), d.data(), n * sizeof(double));
      if (fast) install_fast_serial_ops(x);
      v.push_back(x);
    }
    return v;
  }
  static void free(std::vector<N_Vector>& v) {
    for (N_Vector x : v) N_VDestroy(x);
  }
  static bool same_bits(N_Vector a, N_Vector b) {
    return std::memcmp(NV_DATA_S(a), NV_DATA_S(b), n * sizeof(double)) == 0;
  }
  SUNContext ctx = nullptr;
  std::vector<double> data[3], mask;
};

TEST_F(SerialVectorOps, LinearSumEqualsSundialsInEveryCaseAndAliasing) {
  const double values[] = {1.0, -1.0, 0.5, -0.5, 2.0, 0.0, 1e-3};
  int checked = 0;
  for (double a : values)
    for (double b : values)
      for (int out = 0; out < 3; ++out) {  // z distinct, z = x, z = y
        auto fast = operands(true), ref = operands(false);
        N_VLinearSum(a, fast[0], b, fast[1], fast[out == 0 ? 2 : out - 1]);
        N_VLinearSum_Serial(a, ref[0], b, ref[1], ref[out == 0 ? 2 : out - 1]);
        for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(fast[k], ref[k])) << a << " " << b << " out " << out;
        free(fast);
        free(ref);
        ++checked;
      }
  EXPECT_EQ(checked, 147);
}

TEST_F(SerialVectorOps, LinearCombinationEqualsSundialsPassesForEveryCountAndAliasing) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<std::vector<double>> values(8);
  for (auto& v : values)
    for (sunindextype i = 0; i < n; ++i) v.push_back(u(rng) * std::pow(10.0, (i % 5) - 2));
  const double coefficients[] = {1.0, -1.0, 0.37, 1.0, -2.5, 1e-3, -1.0};
  int checked = 0;
  for (int nvec = 1; nvec <= 7; ++nvec)
    for (int out = -1; out < nvec; ++out) {  // z distinct (-1) or z = X[out]
      std::vector<N_Vector> fast, ref;       // X[0..nvec-1] and a separate z last
      for (int k = 0; k <= nvec; ++k)
        for (auto* set : {&fast, &ref}) {
          N_Vector x = N_VNew_Serial(n, ctx);
          std::memcpy(NV_DATA_S(x), values[k].data(), n * sizeof(double));
          if (set == &fast) install_fast_serial_ops(x);
          set->push_back(x);
        }
      ASSERT_EQ(ref[0]->ops->nvlinearcombination, nullptr) << "SUNDIALS' generic passes are the reference";
      const int z = out < 0 ? nvec : out;
      double c[7];
      std::copy(coefficients, coefficients + nvec, c);
      ASSERT_EQ(N_VLinearCombination(nvec, c, fast.data(), fast[z]), 0);
      ASSERT_EQ(N_VLinearCombination(nvec, c, ref.data(), ref[z]), 0);
      for (int k = 0; k <= nvec; ++k) EXPECT_TRUE(same_bits(fast[k], ref[k])) << nvec << " vectors, z " << z << ", vector " << k;
      free(fast);
      free(ref);
      ++checked;
    }
  EXPECT_EQ(checked, 35);
}

// The residual's finiteness test: a NaN or an infinity anywhere (the
// vectorised body or its remainder) is found; the extremes of the finite
// doubles are not.
TEST(AllFinite, FindsEveryNaNAndInfinityAndNothingElse) {
  const double finite[] = {0.0, -0.0, 1.0, -3.5e300, std::numeric_limits<double>::max(),
                           -std::numeric_limits<double>::max(), std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::min()};
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  std::vector<double> x(37);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = finite[i % std::size(finite)];
  EXPECT_TRUE(all_finite(x.data(), static_cast<long>(x.size())));
  EXPECT_TRUE(all_finite(x.data(), 0));
  for (std::size_t at : {std::size_t{0}, std::size_t{5}, std::size_t{17}, x.size() - 1})
    for (double b : bad) {
      std::vector<double> y = x;
      y[at] = b;
      EXPECT_FALSE(all_finite(y.data(), static_cast<long>(y.size()))) << b << " at " << at;
    }
}

// The physical-range check at every output: values on the bounds are inside,
// one ulp beyond is outside, a NaN is outside any range (also an infinite
// one), and every position of the vectorised body and its remainder counts.
TEST(CountOutside, CountsValuesBeyondTheirBoundsAndNaNs) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const long n = 37;
  std::vector<double> lo(n), hi(n), x(n);
  for (long i = 0; i < n; ++i) {
    lo[i] = i % 3 == 0 ? -inf : -1.0 - i;
    hi[i] = i % 4 == 0 ? inf : 2.0 + i;
    x[i] = i % 2 ? lo[i] : hi[i];  // on a bound (an infinite one included)
    if (!std::isfinite(x[i])) x[i] = 0.5;
  }
  EXPECT_EQ(count_outside(x.data(), lo.data(), hi.data(), n), 0);
  EXPECT_EQ(count_outside(x.data(), lo.data(), hi.data(), 0), 0);
  for (long at : {0L, 5L, 17L, n - 1}) {
    std::vector<double> below = x, above = x, not_a_number = x;
    below[at] = std::isfinite(lo[at]) ? std::nextafter(lo[at], -inf) : lo[at];
    above[at] = std::isfinite(hi[at]) ? std::nextafter(hi[at], inf) : hi[at];
    not_a_number[at] = nan;
    EXPECT_EQ(count_outside(below.data(), lo.data(), hi.data(), n), std::isfinite(lo[at]) ? 1 : 0) << at;
    EXPECT_EQ(count_outside(above.data(), lo.data(), hi.data(), n), std::isfinite(hi[at]) ? 1 : 0) << at;
    EXPECT_EQ(count_outside(not_a_number.data(), lo.data(), hi.data(), n), 1) << at;
  }
  std::vector<double> all_nan(n, nan);
  EXPECT_EQ(count_outside(all_nan.data(), lo.data(), hi.data(), n), n);
}

TEST_F(SerialVectorOps, ScaleNormsAndElementwiseEqualSundials) {
  auto fast = operands(true), ref = operands(false);
  for (double c : {1.0, -1.0, 0.3}) {
    N_VScale(c, fast[0], fast[2]);
    N_VScale_Serial(c, ref[0], ref[2]);
    EXPECT_TRUE(same_bits(fast[2], ref[2])) << c;
    N_VScale(c, fast[1], fast[1]);  // in place
    N_VScale_Serial(c, ref[1], ref[1]);
    EXPECT_TRUE(same_bits(fast[1], ref[1])) << c;
  }
  // Weights positive, as IDA's error weights.
  N_VAbs(fast[1], fast[2]);
  N_VAbs_Serial(ref[1], ref[2]);
  EXPECT_TRUE(same_bits(fast[2], ref[2]));
  // The weighted sum of squares by partial sums: SUNDIALS' to round-off
  // (positive terms: a relative error of a few units in the last place).
  EXPECT_NEAR(N_VWrmsNorm(fast[0], fast[2]), N_VWrmsNorm_Serial(ref[0], ref[2]), 1e-14 * N_VWrmsNorm_Serial(ref[0], ref[2]));
  EXPECT_NEAR(N_VWSqrSumLocal(fast[0], fast[2]), N_VWSqrSumLocal_Serial(ref[0], ref[2]),
              1e-14 * N_VWSqrSumLocal_Serial(ref[0], ref[2]));
  EXPECT_GT(N_VWrmsNorm(fast[0], fast[2]), 0.0);
  N_Vector id = N_VNew_Serial(n, ctx);
  std::memcpy(NV_DATA_S(id), mask.data(), n * sizeof(double));
  EXPECT_EQ(N_VWrmsNormMask(fast[0], fast[2], id), N_VWrmsNormMask_Serial(ref[0], ref[2], id));
  EXPECT_EQ(N_VWSqrSumMaskLocal(fast[0], fast[2], id), N_VWSqrSumMaskLocal_Serial(ref[0], ref[2], id));
  EXPECT_LT(N_VWrmsNormMask(fast[0], fast[2], id), N_VWrmsNorm(fast[0], fast[2]));  // the mask drops terms
  N_VDestroy(id);
  EXPECT_EQ(N_VMin(fast[0]), N_VMin_Serial(ref[0]));
  N_VInv(fast[2], fast[1]);
  N_VInv_Serial(ref[2], ref[1]);
  EXPECT_TRUE(same_bits(fast[1], ref[1]));
  N_VProd(fast[0], fast[1], fast[2]);
  N_VProd_Serial(ref[0], ref[1], ref[2]);
  EXPECT_TRUE(same_bits(fast[2], ref[2]));
  N_VDiv(fast[0], fast[1], fast[2]);
  N_VDiv_Serial(ref[0], ref[1], ref[2]);
  EXPECT_TRUE(same_bits(fast[2], ref[2]));
  N_VConst(0.25, fast[2]);
  N_VConst_Serial(0.25, ref[2]);
  EXPECT_TRUE(same_bits(fast[2], ref[2]));
  // Clones (how IDA makes its own vectors) keep the compiled kernels.
  N_Vector clone = N_VClone(fast[0]);
  EXPECT_EQ(clone->ops->nvlinearsum, fast[0]->ops->nvlinearsum);
  EXPECT_NE(clone->ops->nvlinearsum, ref[0]->ops->nvlinearsum);
  N_VDestroy(clone);
  free(fast);
  free(ref);
}

}  // namespace
}  // namespace fchps
