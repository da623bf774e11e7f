// CARE solver: closed forms, SciPy references, failure modes, Newton–Kleinman.
// How the reference numbers were made (and how to remake them):
// tests/data/care_reference.md.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <string>

#include "fchps/components/control/care.hpp"

namespace fchps::control {
namespace {

using Eigen::MatrixXd;

// Row-major literal.
MatrixXd mat(Eigen::Index rows, Eigen::Index cols, std::initializer_list<double> v) {
  EXPECT_EQ(static_cast<Eigen::Index>(v.size()), rows * cols);
  MatrixXd M(rows, cols);
  auto it = v.begin();
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) M(i, j) = *it++;
  return M;
}

double rel_err(const MatrixXd& X, const MatrixXd& ref) { return (X - ref).norm() / ref.norm(); }

struct Lq {
  MatrixXd A, B, Q, R;
};

CareSolution solve(const Lq& p) { return solve_care(p.A, p.B, p.Q, p.R); }

// Lyapunov's theorem, independent of any eigenvalue solver: X > 0 and
// Ac^T X + X Ac < 0 certify that Ac is Hurwitz.
bool certified_hurwitz(const MatrixXd& Ac, const MatrixXd& X) {
  return Eigen::LLT<MatrixXd>(X).info() == Eigen::Success &&
         Eigen::LLT<MatrixXd>(-(Ac.transpose() * X + X * Ac)).info() == Eigen::Success;
}

// What every solution must satisfy besides matching its reference.
void expect_consistent(const Lq& p, const CareSolution& s) {
  EXPECT_EQ(s.X, s.X.transpose());  // symmetrised exactly
  const MatrixXd BtX = p.B.transpose() * s.X;
  EXPECT_LE((p.R * s.K - BtX).norm(), 1e-13 * BtX.norm()) << "K is not R^-1 B^T X";
}

template <class F> void expect_care_error(F&& call, const std::string& phrase) {
  try {
    call();
    ADD_FAILURE() << "no CareError; expected one mentioning '" << phrase << "'";
  } catch (const CareError& e) {
    EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos) << e.what();
  }
}

// Generic problem: A has two unstable eigenvalues (0.925, 0.411), B has two
// inputs, Q > 0 and R are full.
Lq generic4() {
  return {mat(4, 4, {-0.5, 1.2, 0.3, 0.0, 0.8, 0.1, -1.1, 0.4, 0.0, 0.7, 0.25, 1.5, -0.6, 0.0, 0.9, -0.35}),
          mat(4, 2, {1.0, 0.0, 0.2, 0.5, 0.0, 1.0, 0.3, -0.4}),
          mat(4, 4, {2.0, 0.5, 0.0, 0.1, 0.5, 1.5, 0.2, 0.0, 0.0, 0.2, 1.0, 0.3, 0.1, 0.0, 0.3, 0.8}),
          mat(2, 2, {1.0, 0.2, 0.2, 0.5})};
}

// CAREX example 2.1 (Arnold & Laub 1984, ex. 3; SciPy's "carex #7"): the
// unstable mode is nearly uncontrollable as eps -> 0, so ||Q|| / ||G|| = 2 /
// eps^2 and X spans 1 / eps^2 down to 1/4.
Lq carex21(double eps) {
  return {mat(2, 2, {1.0, 0.0, 0.0, -2.0}), mat(2, 1, {eps, 0.0}), mat(2, 2, {1.0, 1.0, 1.0, 1.0}), mat(1, 1, {1.0})};
}

MatrixXd carex21_exact(double eps) {
  const double root = std::sqrt(1 + eps * eps);
  const double x11 = (1 + root) / (eps * eps), x12 = 1 / (2 + root), x22 = (1 - eps * eps * x12 * x12) / 4;
  return mat(2, 2, {x11, x12, x12, x22});
}

// LQ power split of the paper, linearized: state (inductor current, state of
// charge), input the DC/DC duty command. These exact numbers are also in
// tests/data/care_reference.md.
constexpr double L = 1e-3;        // H, inductance
constexpr double Qmax = 36000;    // C, battery capacity (10 Ah)
constexpr double v_batt = 103.9;  // V, battery voltage v
constexpr double k = 40;          // V, dv/dSOC
constexpr double Pload = 30e3;    // W, load power
constexpr double vst = 250;       // V, stack-side voltage
Lq power_split(double load = Pload) {
  return {mat(2, 2, {0.0, -k / L, 1 / Qmax, load / (Qmax * v_batt * v_batt) * k}), mat(2, 1, {vst / L, 0.0}),
          mat(2, 2, {10.0, 0.0, 0.0, 0.143}), mat(1, 1, {1e6})};
}

TEST(Care, ScalarMatchesClosedForm) {
  // 2 a x - b^2 x^2 / r + q = 0 has roots x = (a r +- sqrt(a^2 r^2 + b^2 q r)) / b^2
  // with closed loop a - b^2 x / r = -+ sqrt(a^2 + b^2 q / r): the stabilizing
  // root takes +. For a < 0 it is evaluated as q r / (sqrt(...) - a r),
  // the same number without cancellation.
  struct Case {
    double a, b, q, r;
  };
  for (const Case& c : {Case{2.0, 0.5, 3.0, 0.25}, Case{-1.5, 2.0, 0.7, 3.0}, Case{-3.0, 1.0, 1e-4, 10.0},
                        Case{1.0, 1.0, 0.0, 1.0}}) {  // last: q = 0, minimum-energy stabilization, x = 2 a r / b^2
    SCOPED_TRACE(testing::Message() << "a=" << c.a << " b=" << c.b << " q=" << c.q << " r=" << c.r);
    const double root = std::sqrt(c.a * c.a * c.r * c.r + c.b * c.b * c.q * c.r);
    const double x = c.a >= 0 ? (c.a * c.r + root) / (c.b * c.b) : c.q * c.r / (root - c.a * c.r);
    const CareSolution s = solve_care(mat(1, 1, {c.a}), mat(1, 1, {c.b}), mat(1, 1, {c.q}), mat(1, 1, {c.r}));
    EXPECT_NEAR(s.X(0, 0), x, 1e-14 * x);
    EXPECT_NEAR(s.K(0, 0), c.b * x / c.r, 1e-14 * c.b * x / c.r);
    const double closed_loop = -std::sqrt(c.a * c.a + c.b * c.b * c.q / c.r);
    EXPECT_NEAR(c.a - c.b * s.K(0, 0), closed_loop, 1e-14 * std::abs(closed_loop));
    EXPECT_LT(s.residual, 1e-12);
  }
}

TEST(Care, DoubleIntegratorExact) {
  const Lq p{mat(2, 2, {0, 1, 0, 0}), mat(2, 1, {0, 1}), MatrixXd::Identity(2, 2), mat(1, 1, {1})};
  const CareSolution s = solve(p);
  const double r3 = std::sqrt(3.0);
  EXPECT_LE(rel_err(s.X, mat(2, 2, {r3, 1, 1, r3})), 1e-14);
  EXPECT_LE(rel_err(s.K, mat(1, 2, {1, r3})), 1e-14);
  EXPECT_LT(s.residual, 1e-12);
  EXPECT_EQ(s.newton_iterations, 0);
  expect_consistent(p, s);
  const MatrixXd Ac = p.A - p.B * s.K;  // s^2 + sqrt(3) s + 1: Hurwitz iff trace < 0 < det
  EXPECT_LT(Ac.trace(), 0);
  EXPECT_GT(Ac.determinant(), 0);
}

TEST(Care, GenericFourStatesMatchScipy) {
  const MatrixXd scipy = mat(4, 4,
                             {2.1513654156943391, 0.8667925626093953, -1.8949526487479518, -2.3817453732494069,
                              0.8667925626093953, 2.9123286593588564, -0.52547061423451569, 1.3387306712624247,
                              -1.8949526487479518, -0.52547061423451569, 4.1232292386703371, 4.4504386208071764,
                              -2.3817453732494069, 1.3387306712624247, 4.4504386208071764, 7.3749394012607681});
  const Lq p = generic4();
  const CareSolution s = solve(p);
  EXPECT_LE(rel_err(s.X, scipy), 1e-9);
  EXPECT_LT(s.residual, 1e-12);
  expect_consistent(p, s);
  EXPECT_TRUE(certified_hurwitz(p.A - p.B * s.K, s.X));
}

TEST(Care, NearlyUncontrollableCarexMatchesClosedFormAndScipy) {
  // ||Q||_1 / ||G||_1 = 2e12 and X11 / X22 = 8e12. Schur on the raw
  // Hamiltonian fails here (residual check; at eps = 1e-8 U11 is singular;
  // see care_reference.md); balancing or scaling must make it as accurate
  // as a well-conditioned case, so no looser tolerance. SciPy itself is off
  // by 1.8e-12 (against 50-digit Newton), hence the separate, tighter
  // comparison with the closed form.
  const MatrixXd scipy = mat(2, 2, {1999999999996.9055, 0.3333333333332778, 0.3333333333332778, 0.24999999999997224});
  const Lq p = carex21(1e-6);
  const CareSolution s = solve(p);
  EXPECT_LE(rel_err(s.X, scipy), 1e-9);
  EXPECT_LE(rel_err(s.X, carex21_exact(1e-6)), 1e-13);
  EXPECT_NEAR(s.X(1, 1), 0.25, 1e-13) << "the small entry survives";
  expect_consistent(p, s);
  // A - B K is upper triangular with eigenvalues -sqrt(1 + eps^2) and -2.
  const MatrixXd Ac = p.A - p.B * s.K;
  EXPECT_EQ(Ac(1, 0), 0.0);
  EXPECT_NEAR(Ac(0, 0), -std::sqrt(1 + 1e-12), 1e-12);
  EXPECT_EQ(Ac(1, 1), -2.0);
}

TEST(Care, NearlyUncontrollableCarexSweep) {
  for (double eps : {1e-2, 1e-4, 1e-6, 1e-8}) {
    SCOPED_TRACE(testing::Message() << "eps=" << eps);
    const MatrixXd exact = carex21_exact(eps);
    const MatrixXd X = solve(carex21(eps)).X;
    EXPECT_LE(rel_err(X, exact), 1e-13);
    EXPECT_NEAR(X(1, 1), exact(1, 1), 1e-13);
    EXPECT_NEAR(X(0, 1), exact(0, 1), 1e-13);
  }
}

TEST(Care, PowerSplitLinearizationMatchesScipy) {
  // X spans 1e-2 to 1e8 (A mixes 4e4 and 3e-5): compared entry by entry so
  // that the small entries count. SciPy's entries are within 5.2e-13
  // (relative) of a 50-digit Newton solution. Without balancing, the Schur
  // method fails on this problem (care_reference.md).
  const MatrixXd scipy = mat(2, 2, {0.012649191839714967, 2.3109726405786746, 2.3109726405786746, 83986435.961264357});
  const Lq p = power_split();
  const CareSolution s = solve(p);
  for (Eigen::Index i = 0; i < 2; ++i)
    for (Eigen::Index j = 0; j < 2; ++j) EXPECT_NEAR(s.X(i, j), scipy(i, j), 1e-9 * std::abs(scipy(i, j))) << i << j;
  expect_consistent(p, s);
  EXPECT_NEAR(s.K(0, 0), vst / L * scipy(0, 0) / 1e6, 1e-9 * s.K(0, 0));
  EXPECT_NEAR(s.K(0, 1), vst / L * scipy(0, 1) / 1e6, 1e-9 * s.K(0, 1));
  EXPECT_TRUE(certified_hurwitz(p.A - p.B * s.K, s.X));
}

TEST(CareFails, UnstableModeWithoutInputIsNotStabilizable) {
  expect_care_error(
      [] { solve_care(mat(2, 2, {1, 2, 0, -3}), MatrixXd::Zero(2, 1), MatrixXd::Identity(2, 2), mat(1, 1, {1})); },
      "U11 is singular");
  // Scalar: U11 is 1 x 1 and exactly 0 (its own largest singular value).
  expect_care_error([] { solve_care(mat(1, 1, {1}), mat(1, 1, {0}), mat(1, 1, {2}), mat(1, 1, {1})); },
                    "U11 is singular");
  // The same defect hidden by a change of coordinates: the unstable mode 2 is
  // uncontrollable. Rounding makes U11 merely near-singular here.
  const MatrixXd T = mat(3, 3, {1.0, 0.3, -0.7, 0.2, 1.5, 0.4, -0.5, 0.6, 0.9}), Ti = T.inverse();
  expect_care_error(
      [&] {
        solve_care(Ti * mat(3, 3, {2, 0, 0, 0, -1, 1, 0, 0, -3}) * T, Ti * mat(3, 1, {0, 1, 1}), T.transpose() * T,
                   mat(1, 1, {1}));
      },
      "U11 is singular");
}

TEST(CareFails, UnobservableUndampedModeIsOnTheImaginaryAxis) {
  // Q = 0 leaves the oscillator (eigenvalues +-i) unobserved: +-i are double
  // eigenvalues of the Hamiltonian.
  expect_care_error(
      [] { solve_care(mat(2, 2, {0, 1, -1, 0}), mat(2, 1, {0, 1}), MatrixXd::Zero(2, 2), mat(1, 1, {1})); },
      "imaginary axis");
  // In other coordinates rounding moves them off the axis by ~1e-9.
  const MatrixXd T = mat(3, 3, {1.0, 0.3, -0.7, 0.2, 1.5, 0.4, -0.5, 0.6, 0.9}), Ti = T.inverse();
  MatrixXd Q = MatrixXd::Zero(3, 3);
  Q(2, 2) = 1;  // observes only the stable mode
  expect_care_error(
      [&] {
        solve_care(Ti * mat(3, 3, {0, 1, 0, -1, 0, 0, 0, 0, -1}) * T, Ti * mat(3, 1, {0, 1, 1}), T.transpose() * Q * T,
                   mat(1, 1, {1}));
      },
      "(Q, A) not detectable");
}

TEST(CareFails, RMustBePositiveDefinite) {
  const Lq p = generic4();
  expect_care_error([&] { solve_care(p.A, p.B, p.Q, mat(2, 2, {1, 2, 2, 1})); }, "R is not positive definite");
  expect_care_error([&] { solve_care(p.A, p.B, p.Q, mat(2, 2, {1, 1, 1, 1})); }, "R is not positive definite");
  expect_care_error([&] { solve_care(p.A, p.B, p.Q, mat(2, 2, {1, 0, 0, 1e-20})); }, "R is numerically singular");
}

TEST(CareFails, BadInput) {
  const Lq p = generic4();
  expect_care_error([&] { solve_care(p.A, p.B.topRows(3), p.Q, p.R); }, "bad dimensions: B");
  expect_care_error([&] { solve_care(p.A, p.B, p.Q, MatrixXd::Identity(3, 3)); }, "bad dimensions: R");
  MatrixXd Q = p.Q;
  Q(0, 1) += 1e-6;
  expect_care_error([&] { solve_care(p.A, p.B, Q, p.R); }, "Q is not symmetric");
  MatrixXd R = p.R;
  R(1, 0) = -R(1, 0);
  expect_care_error([&] { solve_care(p.A, p.B, p.Q, R); }, "R is not symmetric");
  MatrixXd A = p.A;
  A(2, 3) = std::nan("");
  expect_care_error([&] { solve_care(A, p.B, p.Q, p.R); }, "A has a non-finite entry");
  // Finite, but past what double precision can square: named, not LAPACK's "invalid argument".
  expect_care_error([&] { solve_care(p.A, 1e300 * p.B, p.Q, p.R); }, "B R^-1 B^T overflows");
  expect_care_error([&] { refine_care(p.A, p.B, p.Q, p.R, MatrixXd::Zero(3, 3)); }, "bad dimensions: X0");
}

// Newton–Kleinman

TEST(CareNewton, WarmStartAfterOnePercentChangeOfA) {
  const Lq p = generic4();
  const MatrixXd P = mat(4, 4, {0.3, -1.0, 0.5, 0.2, 0.8, 0.1, -0.4, 1.0, -0.6, 0.7, 0.2, -0.3, 0.4, -0.9, 1.0, 0.5});
  Lq moved = p;
  moved.A += 0.01 * p.A.norm() / P.norm() * P;  // ||dA||_F = 1 % of ||A||_F
  const MatrixXd X0 = solve(p).X;
  const MatrixXd reference = solve(moved).X;
  ASSERT_GT(rel_err(X0, reference), 1e-3);  // the warm start is really off
  const CareSolution s = refine_care(moved.A, moved.B, moved.Q, moved.R, X0);
  EXPECT_LE(rel_err(s.X, reference), 1e-10);
  EXPECT_GE(s.newton_iterations, 2);
  EXPECT_LE(s.newton_iterations, 8);
  EXPECT_LT(s.residual, 1e-12);
  expect_consistent(moved, s);
}

TEST(CareNewton, PowerSplitReSolveAfterLoadChange) {
  const Lq moved = power_split(1.01 * Pload);
  const CareSolution s = refine_care(moved.A, moved.B, moved.Q, moved.R, solve(power_split()).X);
  const MatrixXd reference = solve(moved).X;
  for (Eigen::Index i = 0; i < 2; ++i)
    for (Eigen::Index j = 0; j < 2; ++j)
      EXPECT_NEAR(s.X(i, j), reference(i, j), 1e-10 * std::abs(reference(i, j))) << i << j;
  EXPECT_LE(s.newton_iterations, 8);
}

TEST(CareNewton, ExactStartStopsAfterOneIteration) {
  const Lq p = generic4();
  const CareSolution exact = solve(p);
  const CareSolution s = refine_care(p.A, p.B, p.Q, p.R, exact.X);
  EXPECT_EQ(s.newton_iterations, 1);
  EXPECT_LE(rel_err(s.X, exact.X), 1e-13);
}

TEST(CareNewton, ConvergesFromZeroWhenAIsStable) {
  Lq p = generic4();
  p.A -= 1.5 * MatrixXd::Identity(4, 4);  // eigenvalues now below -0.57, so X0 = 0 is stabilizing
  const CareSolution s = refine_care(p.A, p.B, p.Q, p.R, MatrixXd::Zero(4, 4));
  EXPECT_LE(rel_err(s.X, solve(p).X), 1e-10);
  EXPECT_GE(s.newton_iterations, 3);
}

TEST(CareNewton, NonStabilizingStartThrows) {
  const Lq p = generic4();  // A is unstable, so X0 = 0 (K0 = 0) is not stabilizing
  expect_care_error([&] { refine_care(p.A, p.B, p.Q, p.R, MatrixXd::Zero(4, 4)); }, "X0 is not stabilizing");
}

TEST(CareNewton, IterationLimitThrows) {
  Lq p = generic4();
  const MatrixXd X0 = solve(p).X;
  p.A(0, 1) += 0.05;
  expect_care_error([&] { refine_care(p.A, p.B, p.Q, p.R, X0, 1); }, "did not converge in 1 iterations");
}

}  // namespace
}  // namespace fchps::control
