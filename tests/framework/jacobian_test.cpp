// The AD Jacobian against coloured central finite differences, for every
// component type of the library and for every run target; a
// dense column-by-column check that the traced pattern misses nothing; and
// hand-written Jacobians against AD.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "library_instances.hpp"
#include "fchps/framework/assembly.hpp"
#include "support.hpp"
#include "fchps/systems/battery_systems.hpp"
#include "fchps/systems/circuits.hpp"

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

TEST(Jacobian, EveryCatalogComponentMatchesFiniteDifferences) {
  for (const auto& entry : testing::library_instances()) {
    SCOPED_TRACE(entry.label);
    Assembly a = Assembly::isolated(*entry.atomic);
    for (unsigned seed = 1; seed <= 3; ++seed) {
      EXPECT_LT(max_mismatch(a, random_point(a, seed), /*hand=*/false), 1e-6);
      a.use_hand_jacobians(true);
      testing::expect_jacobian_matches(a, seed);  // with hand-written Jacobians, and the pattern
    }
  }
}

TEST(Jacobian, HandWrittenJacobiansEqualAD) {
  for (const auto& entry : testing::library_instances()) {
    SCOPED_TRACE(entry.label);
    Assembly a = Assembly::isolated(*entry.atomic);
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
  for (const auto& name : testing::all_targets()) {
    SCOPED_TRACE(name);
    const PreparedRun p = testing::prepare(name);
    Assembly a(*p.build.model);
    testing::expect_jacobian_matches(a, 11);
  }
}

// The mass matrix dF/dy' (its own colouring over the y' columns) is the
// Jacobian's derivative part: equal to the Jacobian with a = 0, b = 1, and
// with it the Jacobian at any cj follows from the one at another cj, for
// every component type (AD and hand-written) and every run target.
void expect_mass_matrix_is_the_derivative_part(Assembly& a, unsigned seed) {
  Point p = random_point(a, seed);
  const std::size_t nnz = static_cast<std::size_t>(a.pattern().nnz());
  std::vector<double> mass(nnz), part(nnz), j1(nnz), j2(nnz);
  a.mass_matrix(0.3, p.y.data(), p.yp.data(), mass.data());
  std::vector<double> zeros(p.a.size(), 0.0), ones(p.a.size(), 1.0), cj2(p.a.size(), 2.0e4);
  a.jacobian(0.3, p.y.data(), p.yp.data(), zeros.data(), ones.data(), part.data());
  a.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), j1.data());
  a.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), cj2.data(), j2.data());
  for (std::size_t k = 0; k < nnz; ++k) {
    EXPECT_NEAR(mass[k], part[k], 1e-14 * std::max(1.0, std::abs(part[k]))) << "entry " << k;
    const double formed = j1[k] + (cj2[0] - p.b[0]) * mass[k];
    EXPECT_NEAR(formed, j2[k], 1e-12 * std::max({1.0, std::abs(j2[k]), std::abs(j1[k])})) << "entry " << k;
  }
}

TEST(Jacobian, MassMatrixIsTheDerivativePart) {
  for (const auto& entry : testing::library_instances()) {
    SCOPED_TRACE(entry.label);
    Assembly a = Assembly::isolated(*entry.atomic);
    for (bool hand : {false, true}) {
      a.use_hand_jacobians(hand);
      expect_mass_matrix_is_the_derivative_part(a, 5);
    }
  }
  for (const auto& name : testing::all_targets()) {
    SCOPED_TRACE(name);
    const PreparedRun p = testing::prepare(name);
    Assembly a(*p.build.model);
    expect_mass_matrix_is_the_derivative_part(a, 13);
  }
}

// A type that declares its mass part constant has it equal at states,
// derivatives and times far apart (each evaluated by a fresh assembly: an
// assembly evaluates a constant mass part once), and an assembly's second
// evaluation at another state returns the first one's.
TEST(Jacobian, ConstantMassPartsAreConstant) {
  int checked = 0;
  for (const auto& entry : testing::library_instances()) {
    if (!entry.atomic->constant_mass()) continue;
    SCOPED_TRACE(entry.label);
    ++checked;
    Assembly first = Assembly::isolated(*entry.atomic);
    Assembly second = Assembly::isolated(*entry.atomic);
    first.use_hand_jacobians(false), second.use_hand_jacobians(false);
    const Point p = random_point(first, 21), q = random_point(second, 22);
    std::vector<double> at_p(first.pattern().nnz()), at_q(at_p.size()), again(at_p.size());
    first.mass_matrix(0.3, p.y.data(), p.yp.data(), at_p.data());
    second.mass_matrix(250.0, q.y.data(), q.yp.data(), at_q.data());
    first.mass_matrix(250.0, q.y.data(), q.yp.data(), again.data());
    for (std::size_t k = 0; k < at_p.size(); ++k)
      EXPECT_NEAR(at_q[k], at_p[k], 1e-14 * std::max(1.0, std::abs(at_p[k]))) << "entry " << k;
    EXPECT_EQ(again, at_p);
  }
  EXPECT_GE(checked, 3);  // the P2D, SPM and Thevenin cells
}

// A type that declares rows constant_jacobian has them so: its Jacobian at a
// second point and another c_j, from the constants kept at the first, equals
// one evaluated afresh at the second point (every row by AD there), and
// forget_constant_parts() takes them afresh (here after a parameter change).
TEST(Jacobian, ConstantJacobianRowsAreConstant) {
  int checked = 0;
  for (const auto& entry : testing::library_instances()) {
    const auto& c = *entry.atomic;
    bool declares = false;
    for (int i = 0; i < c.equation_count(); ++i) declares = declares || c.constant_jacobian_row(i);
    if (!declares) continue;
    SCOPED_TRACE(entry.label);
    ++checked;
    Assembly kept = Assembly::isolated(c), fresh = Assembly::isolated(c);
    kept.use_hand_jacobians(false), fresh.use_hand_jacobians(false);
    fresh.keep_constant_rows(false);
    const Point p = random_point(kept, 41), q = random_point(kept, 42);
    const std::size_t nnz = static_cast<std::size_t>(kept.pattern().nnz());
    std::vector<double> at_p(nnz), at_q(nnz), expected(nnz), b_q(q.b.size(), 1.9e3);
    kept.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), at_p.data());
    kept.jacobian(250.0, q.y.data(), q.yp.data(), q.a.data(), b_q.data(), at_q.data());
    fresh.jacobian(250.0, q.y.data(), q.yp.data(), q.a.data(), b_q.data(), expected.data());
    for (std::size_t k = 0; k < nnz; ++k)
      EXPECT_NEAR(at_q[k], expected[k], 1e-13 * std::max(1.0, std::abs(expected[k]))) << "entry " << k;
  }
  EXPECT_GE(checked, 1);  // the P2D cell

  // A parameter that scales affine rows: kept constants are stale until forgotten.
  auto model = build_cell_discharge(1.0, 1.0);
  Assembly a(*model);
  const Point p = random_point(a, 43);
  const std::size_t nnz = static_cast<std::size_t>(a.pattern().nnz());
  std::vector<double> before(nnz), stale(nnz), after(nnz), expected(nnz);
  a.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), before.data());
  model->set_parameter("cell.D_s_n", 2.0 * model->parameter("cell.D_s_n").value());
  a.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), stale.data());
  EXPECT_EQ(stale, before);  // kept: the solid diffusion rows are not re-evaluated
  a.forget_constant_parts();
  a.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), after.data());
  Assembly b(*model);
  b.jacobian(0.3, p.y.data(), p.yp.data(), p.a.data(), p.b.data(), expected.data());
  EXPECT_EQ(after, expected);
  EXPECT_NE(after, before);
}

// A component whose trace shows no residual row depending on a y' (most
// of them: resistors, flow elements, algebraic blocks) gets zeros for y' in
// the residual instead of a gathered copy: its residual, evaluated directly
// with two different y', must be the same.
TEST(Jacobian, ResidualsThatTraceNoDerivativeIgnoreIt) {
  int checked = 0;
  for (const auto& entry : testing::library_instances()) {
    Assembly a = Assembly::isolated(*entry.atomic);
    if (a.leaves()[0].reads_derivatives) continue;
    SCOPED_TRACE(entry.label);
    ++checked;
    const Point p = random_point(a, 31), q = random_point(a, 32);
    std::vector<double> with_p(a.equation_count(), 0.0), with_q(with_p.size(), 0.0), assembled(with_p.size());
    Local<double> ep(0.3, p.y.data(), p.yp.data(), with_p.data(), a.discrete().data());
    Local<double> eq(0.3, p.y.data(), q.yp.data(), with_q.data(), a.discrete().data());
    entry.atomic->residual(ep);
    entry.atomic->residual(eq);
    a.residual(0.3, p.y.data(), p.yp.data(), assembled.data());
    for (std::size_t i = 0; i < with_p.size(); ++i) {
      if (std::isnan(with_p[i])) continue;  // a random point may leave a component's domain
      EXPECT_EQ(with_q[i], with_p[i]) << "row " << i;
      EXPECT_EQ(assembled[i], with_p[i]) << "row " << i;
    }
  }
  EXPECT_GE(checked, 20);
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
