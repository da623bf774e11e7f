// The damped Newton method of the initialisation: the consistent start, the
// steady-state start and the re-initialisation after an event each solve
// F(t, y, y') = 0 for one unknown per column, y_j or y'_j, the others held.
// Its Jacobian is the Assembly's exact sparse one with the seeds a_j = 1,
// b_j = 0 (solve for y_j) or a_j = 0, b_j = 1 (solve for y'_j), factored by
// KLU. The KLU analysis depends on the pattern only, fixed for the whole run:
// it is done on the first solve and kept (sim1 solves 167 times). A fresh
// Jacobian is factored with partial pivoting whenever the last full step did
// not contract by 4x; otherwise the iteration goes on with the same factors
// (a restart after an event starts close: one Jacobian instead of four). The
// last factors are kept for one more linear solve (the derivatives of a
// consistent start). The pivots of the last pivoting factorisation for a set
// of unknowns serve the next Jacobians for the same set (KeptPivotLU: the
// restarts after events factor the same structure each time), until they
// meet a zero pivot or a fresh Jacobian's step fails. Internal to the
// framework (used by solver.cpp, and by the bench that compares it with
// KINSOL).
#pragma once

#include <klu.h>

#include <string>
#include <vector>

#include "fchps/framework/assembly.hpp"
#include "fchps/framework/kept_pivot_lu.hpp"

namespace fchps {

struct NewtonCounts {
  long iterations = 0;      // Newton steps
  long jacobians = 0;       // Jacobian evaluations and factorisations
  long residual_evals = 0;  // including the line search's
};

class InitialNewton {
 public:
  InitialNewton(const Assembly& assembly, int klu_ordering);  // ordering: 1 COLAMD, else AMD
  ~InitialNewton();
  InitialNewton(const InitialNewton&) = delete;
  InitialNewton& operator=(const InitialNewton&) = delete;

  // Solves for y_j where unknown_is_y[j], else for y'_j, from the values in
  // y and yp (changed in place). Steps and the stopping test are weighted
  // by 1/(rtol |value| + atol_j), atol_j = abs_tol or atol * nominal, so
  // they are in units of the integration tolerances. Adds its work to
  // `counts`. Throws SolverError at time t, starting with `purpose`, naming
  // the worst equations or the unknown without a pivot.
  void solve(double t, std::vector<double>& y, std::vector<double>& yp, const std::vector<char>& unknown_is_y,
             double rtol, double atol, const char* purpose, NewtonCounts& counts);
  // Overwrites rhs with J^-1 rhs, J the last Jacobian of the last solve if
  // it was for these unknowns, else (that solve started converged, or solved
  // for others) J at (t, y, yp). False if J is singular.
  bool solve_linear(double t, const std::vector<double>& y, const std::vector<double>& yp,
                    const std::vector<char>& unknown_is_y, std::vector<double>& rhs);
  void forget_factors();  // frees the kept factors (the analysis stays)

 private:
  const Assembly& assembly_;
  int ordering_;
  klu_l_common common_;
  klu_l_symbolic* symbolic_ = nullptr;
  // J at (t, y, yp) for these unknowns into numeric_, factored with partial
  // pivoting (null if KLU failed; singular factors are the caller's to name).
  void factor(double t, const std::vector<double>& y, const std::vector<double>& yp,
              const std::vector<char>& unknown_is_y);
  klu_l_numeric* numeric_ = nullptr;  // the last solve's last factorisation, if KLU's
  std::vector<char> factored_for_;     // its unknown_is_y
  KeptPivotLU kept_;                   // the last pivoting factorisation's pivots and its factors
  std::vector<char> kept_for_;         // their unknown_is_y
  bool factors_from_kept_ = false;     // the last factorisation is kept_'s refactorisation
  bool pivot_afresh_ = false;          // the next factorisation pivots (the kept pivots failed a step)
  bool has_factors() const;
  bool singular() const;               // the last factorisation found no pivot for some column
  void apply_inverse(std::vector<double>& v);  // v = J^-1 v with the last factors
  std::vector<double> atol_;           // absolute tolerance of each unknown in this solve
  std::vector<double> weight_;         // 1/(rtol |value| + atol_j) at the iterate last weighed
  std::vector<double> seed_y_, seed_yp_, values_;  // factor()'s seeds and Jacobian values, kept sized
  std::vector<SuiteSparse_long> colptr_, rowind_;  // KLU takes non-const index arrays
};

// "largest residuals: 'eq' = r; ..." for the `count` largest |r| (non-finite first).
std::string worst_residuals(const Assembly& assembly, const double* r, int count);

}  // namespace fchps
