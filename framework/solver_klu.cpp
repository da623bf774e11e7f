// The patch of IDA's linear-solver ops table. Stock SUNDIALS redoes KLU's
// symbolic analysis at every IDAReInit although the pattern is fixed for the
// whole run, and it reuses a stale pivot sequence after a restart; the
// wrappers below keep the analysis, factor afresh where needed and count
// analyses, factorisations and refactorisations. Between KLU's pivoting
// factorisations, the refactorisations and solves are KeptPivotLU's (KLU's
// pivots, without its per-call overhead, its row scaling and divisions). The ops receive only
// the solver object, so a registry maps it back to its simulation.
#include <mutex>
#include <unordered_map>

#include "fchps/framework/solver_impl.hpp"

namespace fchps {

namespace {

// KLU solver objects -> their simulation, for the wrapped linear-solver ops.
std::mutex registry_mutex;
std::unordered_map<SUNLinearSolver, Simulation::Impl*>& registry() {
  static std::unordered_map<SUNLinearSolver, Simulation::Impl*> map;
  return map;
}
Simulation::Impl* impl_of(SUNLinearSolver S) {
  std::lock_guard<std::mutex> lock(registry_mutex);
  return registry().at(S);
}

// IDAReInit makes IDA re-initialise the linear solver, and stock KLU then
// redoes its symbolic analysis although the pattern is fixed for the whole
// run. Keeping the analysis makes sampled-controller restarts cheap.
int klu_initialize_keeping_analysis(SUNLinearSolver S) {
  Simulation::Impl* im = impl_of(S);
  if (im->klu_analyzed && im->options->reuse_klu_analysis) return SUNLS_SUCCESS;
  im->kept_lu.invalidate();  // the next setup analyses and factors afresh
  return im->klu_initialize(S);
}

// KLU's pivots and pattern copied into im's KeptPivotLU, which refactorises
// A on them, for the solves and refactorisations until the next pivoting
// factorisation (if the copy fails, KLU's own carry on).
void capture_factors(Simulation::Impl* im, SUNLinearSolver S, SUNMatrix A) {
  auto* content = static_cast<SUNLinearSolverContent_KLU>(S->content);
  im->kept_lu.capture(content->symbolic, content->numeric, &content->common, SUNSparseMatrix_IndexPointers(A),
                      SUNSparseMatrix_IndexValues(A), SUNSparseMatrix_Data(A));
}

// A fresh numeric factorisation (partial pivoting) on the kept analysis.
int klu_factor_again(Simulation::Impl* im, SUNLinearSolver S, SUNMatrix A) {
  auto* content = static_cast<SUNLinearSolverContent_KLU>(S->content);
  if (content->numeric) sun_klu_free_numeric(&content->numeric, &content->common);
  content->numeric = sun_klu_factor(SUNSparseMatrix_IndexPointers(A), SUNSparseMatrix_IndexValues(A),
                                    SUNSparseMatrix_Data(A), content->symbolic, &content->common);
  content->last_flag = content->numeric ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
  im->kept_lu.invalidate();
  if (content->numeric) capture_factors(im, S, A);
  return content->last_flag;
}

// A refactorisation on the kept pivot sequence without SUNDIALS' condition
// estimate after it (min/max |U_kk|, and when that is small a condest of
// several solves, which in sim1 ran at one setup in six): what the estimate
// guards against, a pivot sequence gone stale, shows where it matters, as a
// Newton convergence failure, and klu_setup_counted then checks the pivots.
// KeptPivotLU refactorises without the row scaling (KLU's pivots are chosen
// with it); KLU's own refactorisation, the fallback when the factors could
// not be captured, keeps it.
int klu_refactor_kept_pivots(Simulation::Impl* im, SUNLinearSolver S, SUNMatrix A) {
  auto* content = static_cast<SUNLinearSolverContent_KLU>(S->content);
  if (im->kept_lu.valid()) {
    content->last_flag = im->kept_lu.refactor(SUNSparseMatrix_Data(A)) ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
    return content->last_flag;
  }
  const int ok = sun_klu_refactor(SUNSparseMatrix_IndexPointers(A), SUNSparseMatrix_IndexValues(A),
                                  SUNSparseMatrix_Data(A), content->symbolic, content->numeric, &content->common);
  content->last_flag = ok ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
  return content->last_flag;
}

// A refactorisation reuses the pivot sequence of the last factorisation.
// After a Newton convergence failure (the iteration matrix may be poor) the
// kept pivots serve only if they pass KLU's own threshold test on the new
// values (most failures come from a Jacobian gone stale, not its pivots:
// the 1C discharge pivots 2 times instead of 6); when they do not, or when a
// refactorisation meets a zero pivot, factor again with pivoting: a stale
// pivot sequence can meet an exact zero and look like a singular Jacobian.
// KeptPivotLU reports every zero pivot, so its pivots also serve after a
// restart (sim1: 11 pivoting factorisations instead of 64, 2 % fewer
// instructions); KLU's own refactorisation, which lets a singleton's zero
// through, pivots afresh after each restart.
int klu_setup_counted(SUNLinearSolver S, SUNMatrix A) {
  Simulation::Impl* im = impl_of(S);
  const bool klu = im->options->linear_solver == LinearSolver::KLU;
  const bool first = klu ? static_cast<SUNLinearSolverContent_KLU>(S->content)->first_factorize != 0 : true;
  const auto start = Clock::now();
  long conv_fails = 0;
  IDAGetNumNonlinSolvConvFails(im->ida, &conv_fails);
  const bool failed_since = conv_fails != im->conv_fails_at_setup;
  im->conv_fails_at_setup = conv_fails;
  int flag;
  if (klu && !first && failed_since && im->kept_lu.valid()) {
    // The kept pivots once more if they pass KLU's threshold test on the new values.
    const bool ok = im->kept_lu.refactor(SUNSparseMatrix_Data(A), /*check_pivots=*/true);
    static_cast<SUNLinearSolverContent_KLU>(S->content)->last_flag = ok ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
    flag = ok ? SUNLS_SUCCESS : klu_factor_again(im, S, A);
    ++(ok ? im->own.klu_refactorizations : im->own.klu_factorizations);
  } else if (klu && !first && ((im->pivot_again && !im->kept_lu.valid()) || failed_since)) {
    flag = klu_factor_again(im, S, A);
    ++im->own.klu_factorizations;
  } else if (klu && !first) {
    flag = klu_refactor_kept_pivots(im, S, A);
    ++im->own.klu_refactorizations;
    if (flag != SUNLS_SUCCESS) {
      flag = klu_factor_again(im, S, A);
      ++im->own.klu_factorizations;
    }
  } else {  // KLU's first setup (analysis and factorisation); the dense and band solvers' every setup
    flag = im->klu_setup(S, A);
    im->own.klu_analyses += klu;
    ++im->own.klu_factorizations;
    if (klu && flag == SUNLS_SUCCESS) capture_factors(im, S, A);
  }
  im->pivot_again = false;
  im->own.linear_setup_time_s += seconds_since(start);
  if (flag == SUNLS_SUCCESS) im->klu_analyzed = true;
  return flag;
}

// x = A^-1 b by the kept factors (what SUNDIALS' KLU solve computes, with
// KLU's own factors when they could not be copied).
int klu_solve_kept(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  Simulation::Impl* im = impl_of(S);
  if (!im->kept_lu.valid()) return im->klu_solve(S, A, x, b, tol);
  im->kept_lu.solve(N_VGetArrayPointer(b), N_VGetArrayPointer(x));
  static_cast<SUNLinearSolverContent_KLU>(S->content)->last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

}  // namespace

void patch_linear_solver_ops(Simulation::Impl& im) {
  {
    std::lock_guard<std::mutex> lock(registry_mutex);
    registry()[im.LS] = &im;
  }
  im.klu_initialize = im.LS->ops->initialize;
  im.klu_setup = im.LS->ops->setup;
  im.klu_solve = im.LS->ops->solve;
  if (im.options->linear_solver == LinearSolver::KLU) {
    im.LS->ops->initialize = klu_initialize_keeping_analysis;
    im.LS->ops->solve = klu_solve_kept;
  }
  im.LS->ops->setup = klu_setup_counted;
}

void unregister_linear_solver(SUNLinearSolver LS) {
  std::lock_guard<std::mutex> lock(registry_mutex);
  registry().erase(LS);
}

}  // namespace fchps
