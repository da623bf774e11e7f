// The AD Jacobian against coloured central finite differences, for every
// component type in the catalog and for the assembled example systems; a
// dense column-by-column check that the traced pattern misses nothing; and
// hand-written Jacobians against AD.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "components/catalog.hpp"
#include "framework/assembly.hpp"
#include "systems/scenarios.hpp"

namespace fchps {
namespace {

struct Point {
  std::vector<double> y, yp, a, b;
};

Point random_point(const Assembly& asm_, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.5, 1.5), s(-1.0, 1.0);
  Point p;
  const int n = asm_.size();
  for (int j = 0; j < n; ++j) {
    const double nominal = asm_.unknowns()[j].nominal;
    p.y.push_back(nominal * u(rng));  // positive: valid for logs and roots
    p.yp.push_back(nominal * s(rng));
    p.a.push_back(1.0);
    p.b.push_back(37.5);  // a typical IDA cj
  }
  return p;
}

// Max over entries of |AD - FD| / max(1, largest |J| in the row): finite
// differences lose digits to cancellation in rows with large terms
// (Robertson's 3e7 y2^2), so the error is measured against the row's scale.
double max_mismatch(Assembly& a, const Point& p, bool hand) {
  std::vector<double> ad(a.pattern().nnz()), fd(a.pattern().nnz());
  a.use_hand_jacobians(hand);
  a.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), ad.data());
  a.jacobian_fd(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), fd.data(), /*central=*/true);
  const auto& P = a.pattern();
  std::vector<double> row_scale(a.equation_count(), 1.0);
  for (int64_t k = 0; k < P.nnz(); ++k) row_scale[P.rowind[k]] = std::max(row_scale[P.rowind[k]], std::abs(ad[k]));
  double worst = 0;
  for (int64_t k = 0; k < P.nnz(); ++k) worst = std::max(worst, std::abs(ad[k] - fd[k]) / row_scale[P.rowind[k]]);
  return worst;
}

// Dense check: perturbing one unknown must change only rows in the pattern.
void expect_pattern_complete(const Assembly& a, const Point& p) {
  const int n = a.size(), rows = a.equation_count();
  std::vector<double> r0(rows), r1(rows), y = p.y, yp = p.yp;
  a.residual(0.3, y.data(), yp.data(), r0.data());
  for (int j = 0; j < n; ++j) {
    for (int which = 0; which < 2; ++which) {
      double& v = which == 0 ? y[j] : yp[j];
      const double saved = v, h = 1e-6 * std::max(1.0, std::abs(v));
      v += h;
      a.residual(0.3, y.data(), yp.data(), r1.data());
      v = saved;
      for (int i = 0; i < rows; ++i)
        if (std::abs(r1[i] - r0[i]) > 1e-12 * std::max(1.0, std::abs(r0[i]))) {
          EXPECT_GE(a.pattern().slot(i, j), 0)
              << "equation '" << a.equation_names()[i] << "' depends on '" << a.unknowns()[j].name
              << (which ? "'' (derivative)" : "'") << " outside the traced pattern";
        }
    }
  }
}

TEST(Jacobian, EveryCatalogComponentMatchesFiniteDifferences) {
  for (const auto& entry : component_catalog()) {
    SCOPED_TRACE(entry.type);
    auto component = entry.make();
    Assembly a = Assembly::isolated(*component);
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const Point p = random_point(a, seed);
      EXPECT_LT(max_mismatch(a, p, /*hand=*/false), 1e-6);
      EXPECT_LT(max_mismatch(a, p, /*hand=*/true), 1e-6);
      expect_pattern_complete(a, p);
    }
  }
}

TEST(Jacobian, HandWrittenJacobiansEqualAD) {
  for (const auto& entry : component_catalog()) {
    SCOPED_TRACE(entry.type);
    auto component = entry.make();
    Assembly a = Assembly::isolated(*component);
    const Point p = random_point(a, 7);
    std::vector<double> ad(a.pattern().nnz()), hand(a.pattern().nnz());
    a.use_hand_jacobians(false);
    a.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), ad.data());
    a.use_hand_jacobians(true);
    a.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), hand.data());
    for (std::size_t k = 0; k < ad.size(); ++k) EXPECT_NEAR(hand[k], ad[k], 1e-14 * std::max(1.0, std::abs(ad[k])));
  }
}

TEST(Jacobian, AssembledSystemsMatchFiniteDifferences) {
  for (const auto& sc : scenarios()) {
    SCOPED_TRACE(sc.name);
    auto model = sc.build();
    Assembly a(*model);
    const Point p = random_point(a, 11);
    EXPECT_LT(max_mismatch(a, p, true), 1e-6);
    expect_pattern_complete(a, p);
  }
}

TEST(Jacobian, SeedsSelectDerivativeColumns) {
  // With a = 0, b = 1 the matrix is dF/dy': for a capacitor that is C on its charge row.
  auto model = build_rc_charge();
  Assembly a(*model);
  Point p = random_point(a, 3);
  std::fill(p.a.begin(), p.a.end(), 0.0);
  std::fill(p.b.begin(), p.b.end(), 1.0);
  std::vector<double> values(a.pattern().nnz());
  a.jacobian(0.0, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), values.data());
  int row = -1;
  for (int i = 0; i < a.equation_count(); ++i)
    if (a.equation_names()[i] == "c.charge") row = i;
  ASSERT_GE(row, 0);
  const int col = a.find("c.v");
  EXPECT_DOUBLE_EQ(values[a.pattern().slot(row, col)], 1e-3);
  double others = 0;
  for (std::size_t k = 0; k < values.size(); ++k)
    if (static_cast<int64_t>(k) != a.pattern().slot(row, col)) others += std::abs(values[k]);
  EXPECT_EQ(others, 0.0);
}

}  // namespace
}  // namespace fchps
