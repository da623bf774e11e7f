// Schur forms, eigenvalues, singular values, balancing and the triangular
// Sylvester solve go through LAPACK (opened on first use: lapack.hpp);
// products, Cholesky and LU solves through Eigen. (Eigen 3.4's own
// eigen-solvers and rcond estimators would also draw false
// -Wmaybe-uninitialized warnings from GCC 12 at -O2.)
#include "fchps/components/control/care.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "fchps/components/control/lapack.hpp"

namespace fchps::control {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double eps = std::numeric_limits<double>::epsilon();

[[noreturn]] void fail(const std::string& why) { throw CareError("CARE: " + why); }

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string shape(const MatrixXd& M) { return std::to_string(M.rows()) + "x" + std::to_string(M.cols()); }

double norm1(const MatrixXd& M) { return M.cwiseAbs().colwise().sum().maxCoeff(); }

lapack_int dim(const MatrixXd& M) { return static_cast<lapack_int>(M.rows()); }

// Ascending eigenvalues of a symmetric matrix (dsyev).
VectorXd symmetric_eigenvalues(MatrixXd M) {
  VectorXd w(M.rows());
  if (lapack().dsyev(LAPACK_COL_MAJOR, 'N', 'L', dim(M), M.data(), dim(M), w.data()) != 0)
    fail("symmetric eigenvalue solver (dsyev) failed");
  return w;
}

// Descending singular values (dgesvd).
VectorXd singular_values(MatrixXd M) {
  const lapack_int n = dim(M);
  VectorXd s(n), superb(std::max<lapack_int>(n - 1, 1));
  const lapack_int info =
      lapack().dgesvd(LAPACK_COL_MAJOR, 'N', 'N', n, n, M.data(), n, s.data(), nullptr, 1, nullptr, 1, superb.data());
  if (info != 0) fail("singular value decomposition (dgesvd) failed");
  return s;
}

lapack_logical open_left_half_plane(const double* re, const double* /*im*/) { return *re < 0.0; }

// Real Schur form M = U T U^T in LAPACK's canonical form (what dtrsyl
// expects), optionally with the open left half plane ordered first.
struct Schur {
  MatrixXd T, U;
  VectorXd re, im;        // eigenvalues, in the order of T's diagonal
  lapack_int stable = 0;  // how many were ordered first (when sorted)
  lapack_int info = 0;    // 0, or N+1 / N+2 when the reordering failed
};

Schur schur(MatrixXd M, bool sort_stable) {
  const lapack_int n = dim(M);
  Schur s{std::move(M), MatrixXd(n, n), VectorXd(n), VectorXd(n)};
  s.info = lapack().dgees(LAPACK_COL_MAJOR, 'V', sort_stable ? 'S' : 'N', sort_stable ? open_left_half_plane : nullptr,
                         n, s.T.data(), n, &s.stable, s.re.data(), s.im.data(), s.U.data(), n);
  if (s.info < 0) fail("internal error: dgees argument " + std::to_string(-s.info) + " invalid");
  if (s.info > 0 && s.info <= n) fail("the QR algorithm did not converge (dgees info " + std::to_string(s.info) + ")");
  return s;
}

// Checked, symmetrised data shared by both solvers.
struct Problem {
  MatrixXd A, B, Q, R;
  Eigen::LLT<MatrixXd> R_chol;
  MatrixXd G;  // B R^-1 B^T
};

void require_symmetric(const MatrixXd& M, const char* name) {
  // Tolerates the rounding of a product such as C^T C, not a wrong matrix.
  if ((M - M.transpose()).norm() > 100 * eps * M.norm()) fail(std::string(name) + " is not symmetric");
}

Problem check(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  const Index n = A.rows(), m = B.cols();
  if (n == 0 || A.cols() != n) fail("bad dimensions: A must be square and non-empty, is " + shape(A));
  if (B.rows() != n || m == 0)
    fail("bad dimensions: B must have " + std::to_string(n) + " rows and at least one column, is " + shape(B));
  if (Q.rows() != n || Q.cols() != n) fail("bad dimensions: Q must be " + shape(A) + ", is " + shape(Q));
  if (R.rows() != m || R.cols() != m)
    fail("bad dimensions: R must be " + std::to_string(m) + "x" + std::to_string(m) + ", is " + shape(R));
  for (const auto& [M, name] : {std::pair<const MatrixXd&, const char*>{A, "A"}, {B, "B"}, {Q, "Q"}, {R, "R"}})
    if (!M.allFinite()) fail(std::string(name) + " has a non-finite entry");
  require_symmetric(Q, "Q");
  require_symmetric(R, "R");
  Problem p{A, B, (Q + Q.transpose()) / 2, (R + R.transpose()) / 2, {}, {}};
  const VectorXd r = symmetric_eigenvalues(p.R);
  if (!(r(0) > 0)) fail("R is not positive definite (smallest eigenvalue " + num(r(0)) + ")");
  if (!(r(0) >= eps * r(m - 1))) fail("R is numerically singular (condition number " + num(r(m - 1) / r(0)) + ")");
  p.R_chol.compute(p.R);
  // G = W^T W with W = L^-1 B^T: symmetric positive semidefinite by construction.
  const MatrixXd W = p.R_chol.matrixL().solve(B.transpose());
  p.G = W.transpose() * W;
  // Finite data whose product overflows (an inductance of 1e-300 H puts 1e300
  // into B): LAPACK would only report an invalid argument.
  if (!p.G.allFinite())
    fail("B R^-1 B^T overflows (B has entries up to " + num(B.cwiseAbs().maxCoeff()) + ", R's smallest eigenvalue is " +
         num(r(0)) + "): the problem is scaled beyond double precision");
  return p;
}

// Gain, residual and the two a-posteriori checks, common to both solvers.
CareSolution finish(const Problem& p, const MatrixXd& X, int iterations) {
  CareSolution s;
  s.X = X;
  s.K = p.R_chol.solve(p.B.transpose() * X);
  s.newton_iterations = iterations;
  const MatrixXd AX = p.A.transpose() * X;  // A^T X + X A = AX + AX^T as X is symmetric
  const MatrixXd XGX = X * p.G * X;
  const double res = (AX + AX.transpose() - XGX + p.Q).norm();
  s.residual = res / std::max(1.0, p.Q.norm());
  // Judged against the size of the terms that cancel, not against ||Q||: a
  // badly scaled problem (large X) leaves a large absolute residual even when
  // X is accurate. This catches breakdowns; it is no accuracy claim.
  const double terms = 2 * AX.norm() + XGX.norm() + p.Q.norm();
  if (!(res <= 1e-8 * terms)) fail("residual too large: " + num(res) + " against terms of size " + num(terms));
  const double re = schur(p.A - p.B * s.K, false).re.maxCoeff();
  if (!(re < 0)) fail("closed loop A - B K is not stable (eigenvalue with real part " + num(re) + ")");
  return s;
}

// Solves Ac^T X + X Ac = C for Hurwitz Ac by Bartels–Stewart.
MatrixXd solve_lyapunov(const MatrixXd& Ac, const MatrixXd& C, const std::string& unstable_reason) {
  const lapack_int n = dim(Ac);
  const Schur s = schur(Ac, false);
  const double re = s.re.maxCoeff();
  if (!(re < 0)) fail(unstable_reason + " (A - B K has an eigenvalue with real part " + num(re) + ")");
  // With Ac = U T U^T and Y = U^T X U: T^T Y + Y T = U^T C U, quasi-triangular.
  MatrixXd Y = s.U.transpose() * C * s.U;
  double scale = 1.0;  // dtrsyl returns scale * Y, scale <= 1, to avoid overflow
  const lapack_int info =
      lapack().dtrsyl(LAPACK_COL_MAJOR, 'T', 'N', 1, n, n, s.T.data(), n, s.T.data(), n, Y.data(), n, &scale);
  if (info < 0) fail("internal error: dtrsyl argument " + std::to_string(-info) + " invalid");
  if (info > 0) fail("Lyapunov equation nearly singular (closed-loop eigenvalues near the imaginary axis)");
  const MatrixXd X = s.U * (Y / scale) * s.U.transpose();
  return (X + X.transpose()) / 2;
}

}  // namespace

CareSolution solve_care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  const Problem p = check(A, B, Q, R);
  const Index n = A.rows();
  const auto N = static_cast<lapack_int>(2 * n);

  // Symplectic balancing (Benner 2001, as SciPy does): new state coordinates
  // E x with E diagonal, powers of two (exact), chosen from LAPACK's balancing
  // of |H|. It turns H into [E A E^-1, -E G E; -E^-1 Q E^-1, ...] and X into
  // E^-1 X E^-1. States of very different magnitudes (the power-split model
  // mixes entries of 1e4 and 1e-5, its X spans 1e-2 to 1e8) otherwise cost
  // most digits of the small entries of X.
  MatrixXd H(2 * n, 2 * n);
  H << p.A, -p.G, -p.Q, -p.A.transpose();
  MatrixXd M = H.cwiseAbs();
  M.diagonal().setZero();
  VectorXd d(2 * n);
  lapack_int ilo = 0, ihi = 0;
  if (lapack().dgebal(LAPACK_COL_MAJOR, 'S', N, M.data(), N, &ilo, &ihi, d.data()) != 0)
    fail("balancing (dgebal) failed");
  VectorXd e(n);
  for (Index i = 0; i < n; ++i) {
    e(i) = std::exp2(std::round((std::log2(d(n + i)) - std::log2(d(i))) / 2));
    // A decoupled state (a zero row or column of |H|, e.g. B = 0 and n = 1)
    // gets no usable balancing factor: leave its units alone.
    if (!std::isfinite(e(i)) || e(i) == 0.0) e(i) = 1.0;
  }
  const MatrixXd Ab = e.asDiagonal() * p.A * e.cwiseInverse().asDiagonal();
  const MatrixXd Gb = e.asDiagonal() * p.G * e.asDiagonal();
  const MatrixXd Qb = e.cwiseInverse().asDiagonal() * p.Q * e.cwiseInverse().asDiagonal();

  // SLICOT's scaling (SB02MD), on the balanced data: X = s X' with X' solving
  // the CARE for (A, sG, Q/s), s balancing ||sG||_1 = ||Q/s||_1. When Q and G
  // differ by orders of magnitude, the stable subspace is otherwise nearly
  // orthogonal to [I; 0] (X' large, U11 nearly singular) and digits are lost
  // in X = U21 U11^-1. Balancing largely covers this (the tests pass without
  // the scaling, not without the balancing); the scaling is cheap insurance.
  const double qn = norm1(Qb), gn = norm1(Gb);
  const double s = (qn > 0 && gn > 0) ? std::sqrt(qn / gn) : 1.0;
  H << Ab, -s * Gb, -Qb / s, -Ab.transpose();
  const double h_norm = norm1(H);
  if (!H.allFinite() || !std::isfinite(h_norm))
    fail("the balanced Hamiltonian has a non-finite entry: A, B, Q or R is scaled beyond double precision (entries of A "
         "up to " + num(p.A.cwiseAbs().maxCoeff()) + ", of B up to " + num(p.B.cwiseAbs().maxCoeff()) + ")");

  const Schur S = schur(std::move(H), true);
  // Backward-stable eigenvalues are exact for H + E, ||E|| ~ eps ||H||. A
  // Hamiltonian eigenvalue on the axis is (at least) double and generically
  // defective, so rounding moves it off the axis by O(sqrt(eps) ||H||) (up to
  // 0.3 sqrt(eps) ||H|| seen on rotated test problems): anything within
  // 10 sqrt(eps) ||H|| is indistinguishable from an axis eigenvalue.
  const double axis = S.re.cwiseAbs().minCoeff();
  if (axis <= 10 * std::sqrt(eps) * h_norm)
    fail("the Hamiltonian has eigenvalues on or numerically near the imaginary axis (|Re(lambda)| = " + num(axis) +
         "): (A, B) not stabilizable or (Q, A) not detectable");
  if (S.info != 0)  // 2n+1: could not reorder; 2n+2: rounding moved eigenvalues across after reordering
    fail("reordering the Schur form of the Hamiltonian failed (dgees info " + std::to_string(S.info) + ")");
  if (S.stable != n)
    fail("the Hamiltonian has " + std::to_string(S.stable) + " stable eigenvalues, expected " + std::to_string(n));

  // The stable invariant subspace span[U11; U21] is the graph of X' = U21 U11^-1
  // when U11 is invertible. X' inherits a relative error of about
  // eps cond(U11); past 1e-3 / eps nothing useful is left, and an exactly
  // singular U11 (no stabilizing solution) computes as cond ~ 1e15 to inf.
  // Solved as U11^T X'^T = U21^T rather than through an inverse.
  const MatrixXd U11 = S.U.topLeftCorner(n, n), U21 = S.U.bottomLeftCorner(n, n);
  const VectorXd sigma = singular_values(U11);
  // [U11; U21] has orthonormal columns, so sigma(0) <= 1; comparing with 1
  // also catches U11 = 0 when n = 1 (where sigma(0) = sigma(n-1)).
  if (!(sigma(n - 1) >= 1e3 * eps * std::max(sigma(0), 1.0)))
    fail("U11 is singular (condition number " +
         num(sigma(n - 1) > 0 ? sigma(0) / sigma(n - 1) : std::numeric_limits<double>::infinity()) +
         "): no stabilizing solution, (A, B) not stabilizable");
  const MatrixXd Xs = U11.transpose().partialPivLu().solve(U21.transpose()).transpose();
  return finish(p, s * e.asDiagonal() * ((Xs + Xs.transpose()) / 2) * e.asDiagonal(), 0);
}

CareSolution refine_care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                         const MatrixXd& X0, int max_iterations, double tol) {
  const Problem p = check(A, B, Q, R);
  if (X0.rows() != A.rows() || X0.cols() != A.rows())
    fail("bad dimensions: X0 must be " + shape(A) + ", is " + shape(X0));
  if (!X0.allFinite()) fail("X0 has a non-finite entry");
  if (max_iterations < 1 || !(tol > 0)) fail("max_iterations must be at least 1 and tol positive");

  MatrixXd X = (X0 + X0.transpose()) / 2;
  double change = 0.0;
  for (int k = 1; k <= max_iterations; ++k) {
    const MatrixXd K = p.R_chol.solve(p.B.transpose() * X);
    // Kleinman: if A - B K0 is Hurwitz, so is every later closed loop, and the
    // iterates converge to the stabilizing solution, quadratically near it.
    const std::string unstable =
        k == 1 ? "X0 is not stabilizing" : "Newton-Kleinman lost stability at iteration " + std::to_string(k);
    const MatrixXd next = solve_lyapunov(p.A - p.B * K, -(p.Q + K.transpose() * p.R * K), unstable);
    change = (next - X).norm() / std::max(1.0, next.norm());
    X = next;
    if (change <= tol) return finish(p, X, k);
  }
  fail("Newton-Kleinman did not converge in " + std::to_string(max_iterations) + " iterations (last relative change " +
       num(change) + ")");
}

}  // namespace fchps::control
