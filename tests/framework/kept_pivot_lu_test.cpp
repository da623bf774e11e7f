// KeptPivotLU against KLU itself: on matrices whose block triangular form
// has singletons, larger blocks and entries above the blocks, hidden by
// random row and column permutations, the refactorisation and the solve on
// KLU's pivots (chosen with each of KLU's row scalings) solve the system to
// round-off and agree with klu_l_refactor and klu_l_solve to round-off. A
// zero pivot on the kept sequence is reported, as KLU reports it.
#include <gtest/gtest.h>
#include <klu.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "fchps/framework/kept_pivot_lu.hpp"

namespace fchps {
namespace {

// A compressed-column matrix: block upper triangular in a hidden order.
struct Csc {
  SuiteSparse_long n = 0;
  std::vector<SuiteSparse_long> p, i;
  std::vector<double> x;
  std::vector<int> block_size_of_column;  // the size of each column's hidden diagonal block
};

Csc hidden_block_triangular(std::mt19937_64& rng) {
  const std::vector<int> sizes = {1, 5, 1, 1, 12, 3, 1, 8, 2, 1};
  std::vector<int> block_of;
  for (int b = 0; b < static_cast<int>(sizes.size()); ++b) block_of.insert(block_of.end(), sizes[b], b);
  const int n = static_cast<int>(block_of.size());
  std::vector<int> row_perm(n), col_perm(n);
  std::iota(row_perm.begin(), row_perm.end(), 0), std::iota(col_perm.begin(), col_perm.end(), 0);
  std::shuffle(row_perm.begin(), row_perm.end(), rng), std::shuffle(col_perm.begin(), col_perm.end(), rng);
  std::bernoulli_distribution in_block(0.35), above(0.12);
  std::vector<std::vector<int>> rows_of_col(n);
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < n; ++r) {
      const bool keep = r == c || (block_of[r] == block_of[c] && in_block(rng)) || (block_of[r] < block_of[c] && above(rng));
      if (keep) rows_of_col[col_perm[c]].push_back(row_perm[r]);
    }
  Csc a;
  a.n = n;
  a.p.push_back(0);
  for (auto& rows : rows_of_col) {
    std::sort(rows.begin(), rows.end());
    a.i.insert(a.i.end(), rows.begin(), rows.end());
    a.p.push_back(static_cast<SuiteSparse_long>(a.i.size()));
  }
  a.x.resize(a.i.size());
  a.block_size_of_column.resize(n);
  for (int c = 0; c < n; ++c) a.block_size_of_column[col_perm[c]] = sizes[block_of[c]];
  return a;
}

// Random values spread over 2 `decades` + 1 powers of ten.
void fill_values(Csc& a, std::mt19937_64& rng, int decades) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-decades, decades);
  for (double& v : a.x) v = u(rng) * std::pow(10.0, decade(rng));
}

class KeptPivotLUTest : public ::testing::TestWithParam<int> {  // KLU's row scaling: 0, 1 or 2
 protected:
  void SetUp() override {
    klu_l_defaults(&common);
    common.scale = GetParam();
  }
  void TearDown() override {
    if (numeric) klu_l_free_numeric(&numeric, &common);
    if (symbolic) klu_l_free_symbolic(&symbolic, &common);
  }
  void factor(Csc& a) {
    TearDown();
    symbolic = klu_l_analyze(a.n, a.p.data(), a.i.data(), &common);
    ASSERT_NE(symbolic, nullptr);
    ASSERT_GT(symbolic->nblocks, 3) << "the test matrix should have a block triangular form";
    numeric = klu_l_factor(a.p.data(), a.i.data(), a.x.data(), symbolic, &common);
    ASSERT_NE(numeric, nullptr);
    ASSERT_TRUE(lu.capture(symbolic, numeric, &common, a.p.data(), a.i.data(), a.x.data()));
  }
  klu_l_common common;
  klu_l_symbolic* symbolic = nullptr;
  klu_l_numeric* numeric = nullptr;
  KeptPivotLU lu;
};

// Values within one decade (condition numbers of 1e2-1e7 here) and over
// seven (up to 1e16: then only the residual is a sharp check).
TEST_P(KeptPivotLUTest, RefactorisationsAndSolvesAgreeWithKluToRoundOff) {
  for (int decades : {0, 3}) {
    SCOPED_TRACE("values over " + std::to_string(2 * decades + 1) + " decades");
    std::mt19937_64 rng(7 + GetParam());
    Csc a = hidden_block_triangular(rng);
    fill_values(a, rng, decades);
    factor(a);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int round = 0; round < 5; ++round) {
      if (round > 0) {  // new values on the same pattern, refactorised on the kept pivots by both
        for (double& v : a.x) v *= 1.0 + 0.2 * u(rng);
        ASSERT_TRUE(klu_l_refactor(a.p.data(), a.i.data(), a.x.data(), symbolic, numeric, &common));
        ASSERT_TRUE(lu.refactor(a.x.data()));
      }
      std::vector<double> b(a.n);
      for (double& v : b) v = u(rng);
      std::vector<double> by_klu = b, ours(a.n);
      ASSERT_TRUE(klu_l_solve(symbolic, numeric, a.n, 1, by_klu.data(), &common));
      lu.solve(b.data(), ours.data());
      // The same pivots, unscaled and multiplied by the pivots'
      // reciprocals: KLU's solution to round-off, within a small multiple of
      // the condition number times the rounding unit...
      ASSERT_TRUE(klu_l_condest(a.p.data(), a.x.data(), symbolic, numeric, &common));
      double largest = 0.0;
      for (double v : by_klu) largest = std::max(largest, std::fabs(v));
      const double bound = 64.0 * std::numeric_limits<double>::epsilon() * common.condest * largest;
      for (SuiteSparse_long k = 0; k < a.n; ++k)
        ASSERT_NEAR(ours[k], by_klu[k], bound) << "round " << round << ", x[" << k << "]";
      // ...and the solution: A x = b to round-off (backward stable).
      std::vector<double> ax(a.n, 0.0);
      double scale = 0.0;
      for (SuiteSparse_long c = 0; c < a.n; ++c)
        for (SuiteSparse_long p = a.p[c]; p < a.p[c + 1]; ++p) {
          ax[a.i[p]] += a.x[p] * ours[c];
          scale = std::max(scale, std::fabs(a.x[p] * ours[c]));
        }
      for (SuiteSparse_long r = 0; r < a.n; ++r)
        EXPECT_NEAR(ax[r], b[r], 1e-12 * (scale + 1.0)) << "round " << round << ", row " << r;
    }
    // The solve may overwrite its right-hand side.
    std::vector<double> b(a.n, 1.0), separate(a.n);
    lu.solve(b.data(), separate.data());
    lu.solve(b.data(), b.data());
    EXPECT_EQ(b, separate);
  }
}

TEST_P(KeptPivotLUTest, AZeroPivotOnTheKeptSequenceIsReported) {
  std::mt19937_64 rng(19 + GetParam());
  Csc a = hidden_block_triangular(rng);
  fill_values(a, rng, 3);
  factor(a);
  const std::vector<double> good = a.x;
  // A column of zeros makes the matrix singular: a pivot of its block is zero.
  auto zero_column_in_block_of_size = [&](int size) {
    a.x = good;
    const auto col = std::find(a.block_size_of_column.begin(), a.block_size_of_column.end(), size) -
                     a.block_size_of_column.begin();
    for (SuiteSparse_long p = a.p[col]; p < a.p[col + 1]; ++p) a.x[p] = 0.0;
  };
  zero_column_in_block_of_size(12);  // inside a block: KLU reports it too
  EXPECT_FALSE(klu_l_refactor(a.p.data(), a.i.data(), a.x.data(), symbolic, numeric, &common));
  EXPECT_FALSE(lu.refactor(a.x.data()));
  EXPECT_FALSE(lu.valid());
  ASSERT_TRUE(lu.capture(symbolic, numeric, &common, a.p.data(), a.i.data(), good.data()));
  // A singleton: KLU's refactorisation lets it through to a division by
  // zero in the solve; this one reports it.
  zero_column_in_block_of_size(1);
  EXPECT_FALSE(lu.refactor(a.x.data()));
  // Captured again after a good factorisation, it works again.
  a.x = good;
  klu_l_free_numeric(&numeric, &common);
  numeric = klu_l_factor(a.p.data(), a.i.data(), a.x.data(), symbolic, &common);
  ASSERT_NE(numeric, nullptr);
  ASSERT_TRUE(lu.capture(symbolic, numeric, &common, a.p.data(), a.i.data(), a.x.data()));
  EXPECT_TRUE(lu.refactor(a.x.data()));
}

// The check of the kept pivots (KLU's threshold test, rows scaled as at the
// capture): KLU's own choice passes it on the values it was chosen for; a
// pivot made a billion times smaller, which is no zero, fails it, where the
// refactorisation without the check goes through.
TEST_P(KeptPivotLUTest, StalePivotsFailTheCheckAndKlusOwnPassIt) {
  for (int decades : {0, 3}) {
    std::mt19937_64 rng(31 + GetParam());
    Csc a = hidden_block_triangular(rng);
    fill_values(a, rng, decades);
    factor(a);
    EXPECT_TRUE(lu.refactor(a.x.data(), /*check_pivots=*/true)) << decades;
    // The first pivot of the largest block: A's own entry (nothing updates it yet).
    std::vector<SuiteSparse_long> P(a.n), Q(a.n), R(symbolic->nblocks + 1);
    ASSERT_TRUE(klu_l_extract(numeric, symbolic, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                              nullptr, nullptr, P.data(), Q.data(), nullptr, R.data(), &common));
    SuiteSparse_long k1 = 0, size = 0;  // the largest block
    for (SuiteSparse_long b = 0; b < symbolic->nblocks; ++b)
      if (R[b + 1] - R[b] > size) k1 = R[b], size = R[b + 1] - R[b];
    ASSERT_GE(size, 3);
    const SuiteSparse_long col = Q[k1], row = P[k1];
    const std::vector<double> good = a.x;
    for (SuiteSparse_long p = a.p[col]; p < a.p[col + 1]; ++p)
      if (a.i[p] == row) a.x[p] *= 1e-9;
    std::vector<SuiteSparse_long> pivotal_row(a.n);
    for (SuiteSparse_long k = 0; k < a.n; ++k) pivotal_row[P[k]] = k;
    bool column_has_more_in_block = false;  // else the shrunken pivot would have nothing to be compared with
    for (SuiteSparse_long p = a.p[col]; p < a.p[col + 1]; ++p)
      column_has_more_in_block = column_has_more_in_block ||
                                 (a.i[p] != row && pivotal_row[a.i[p]] > k1 && pivotal_row[a.i[p]] < k1 + size);
    ASSERT_TRUE(column_has_more_in_block);
    EXPECT_TRUE(lu.refactor(a.x.data())) << decades;
    EXPECT_FALSE(lu.refactor(a.x.data(), /*check_pivots=*/true)) << decades;
    EXPECT_FALSE(lu.valid());
  }
}

INSTANTIATE_TEST_SUITE_P(RowScalings, KeptPivotLUTest, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(info.param == 0 ? "none" : info.param == 1 ? "sums" : "maxima");
                         });

}  // namespace
}  // namespace fchps
