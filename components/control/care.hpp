// Continuous algebraic Riccati equation (CARE) for LQ state feedback:
//   A^T X + X A - X B R^-1 B^T X + Q = 0,
// solved for the stabilizing X (A - B K Hurwitz, K = R^-1 B^T X), which
// minimises the integral of x^T Q x + u^T R u under u = -K x.
//
// solve_care is the reference solve (Laub's Schur method); refine_care is
// Newton–Kleinman from a warm start, for cheap re-solves when A or B move a
// little. Neither is on a hot path: they allocate freely.
#pragma once

#include <stdexcept>

#include <Eigen/Dense>

namespace fchps::control {

// Every failure, with the reason in words (bad input, no stabilizing
// solution, numerical breakdown).
class CareError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CareSolution {
  Eigen::MatrixXd X;      // symmetric stabilizing solution
  Eigen::MatrixXd K;      // LQ gain R^{-1} B^T X
  double residual = 0.0;  // ||A^T X + X A - X B R^-1 B^T X + Q||_F / max(1, ||Q||_F)
  int newton_iterations = 0;  // Lyapunov solves done by refine_care (0 for solve_care)
};

// Laub's Schur method on the Hamiltonian [A, -G; -Q, -A^T], G = B R^-1 B^T,
// after symplectic balancing (a diagonal, power-of-two change of state
// coordinates, as in SciPy) and SLICOT's scaling (G' = sG, Q' = Q/s,
// s = sqrt(||Q||_1 / ||G||_1), X = s X'): ordered real Schur form (LAPACK
// dgees, Re(lambda) < 0 first), X = U21 U11^-1 by an LU solve, symmetrised.
// A is n x n, B n x m, Q n x n symmetric (positive semidefinite in the LQ
// setting, which the diagnoses below assume), R m x m symmetric positive
// definite. Throws CareError for bad dimensions, non-finite entries,
// non-symmetric Q or R, R not positive definite, Hamiltonian eigenvalues
// within 10 sqrt(eps) ||H||_1 of the imaginary axis ("(A, B) not
// stabilizable or (Q, A) not detectable"), a stable eigenvalue count other
// than n, U11 singular (cond > 1e-3 / eps: (A, B) not stabilizable), a
// residual above 1e-8 times the size of the equation's terms, or a closed
// loop A - B K that is not Hurwitz.
CareSolution solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R);

// Newton–Kleinman from a stabilizing warm start X0: each iteration sets
// K = R^-1 B^T X and solves (A - B K)^T X+ + X+ (A - B K) = -(Q + K^T R K)
// (Bartels–Stewart: LAPACK dgees + dtrsyl); it stops when
// ||X+ - X||_F <= tol max(1, ||X+||_F). Throws CareError for the input
// errors above, if A - B K0 is not Hurwitz (X0 not stabilizing), if
// stability is lost on the way, or if it does not converge in
// max_iterations (X0 is symmetrised first; max_iterations < 1 or tol <= 0 is
// an input error). The result passes the same residual and closed-loop
// checks as solve_care and reports newton_iterations.
CareSolution refine_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                         const Eigen::MatrixXd& R, const Eigen::MatrixXd& X0, int max_iterations = 30,
                         double tol = 1e-13);

}  // namespace fchps::control
