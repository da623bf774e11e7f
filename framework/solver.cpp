#include "framework/solver.hpp"
#include "framework/serial_vector_ops.hpp"

#include <ida/ida.h>
#include <klu.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace fchps {

static_assert(sizeof(sunindextype) == sizeof(int64_t), "fchps expects 64-bit SUNDIALS indices");
static_assert(sizeof(SuiteSparse_long) == sizeof(int64_t), "fchps expects 64-bit KLU indices");

using Clock = std::chrono::steady_clock;
static double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

SolverStats& SolverStats::operator+=(const SolverStats& o) {
  steps += o.steps;
  residual_evals += o.residual_evals;
  jacobian_evals += o.jacobian_evals;
  nonlinear_iterations += o.nonlinear_iterations;
  error_test_failures += o.error_test_failures;
  convergence_failures += o.convergence_failures;
  root_evals += o.root_evals;
  klu_analyses += o.klu_analyses;
  klu_factorizations += o.klu_factorizations;
  klu_refactorizations += o.klu_refactorizations;
  reinits += o.reinits;
  events += o.events;
  ic_newton_iterations += o.ic_newton_iterations;
  wall_time_s += o.wall_time_s;
  residual_time_s += o.residual_time_s;
  jacobian_time_s += o.jacobian_time_s;
  linear_setup_time_s += o.linear_setup_time_s;
  return *this;
}

struct Simulation::Impl {
  Assembly* assembly = nullptr;
  const SolverOptions* options = nullptr;
  SUNContext ctx = nullptr;
  void* ida = nullptr;
  N_Vector y = nullptr, yp = nullptr, atol = nullptr, id = nullptr, constraints = nullptr;
  SUNMatrix J = nullptr;
  SUNLinearSolver LS = nullptr;
  std::vector<double> ones, cj;  // Jacobian seeds: a_j = 1, b_j = cj
  std::vector<double> csc_values;  // for the dense and band solvers: CSC values, then scattered
  SolverStats ida_before_reinit;  // IDA's counters reset at IDAReInit: keep the sums
  SolverStats own;                // counters and timers kept by fchps itself
  std::string last_error;
  int (*klu_initialize)(SUNLinearSolver) = nullptr;
  int (*klu_setup)(SUNLinearSolver, SUNMatrix) = nullptr;
  bool klu_analyzed = false;
  bool pivot_again = false;  // the next factorisation pivots afresh (after a restart)
  // The initialisation Newton's KLU analysis (ordering and block structure
  // depend on the pattern only, fixed for the whole run): done on the first
  // call, kept for the others (sim1 calls Newton 167 times). Every Newton
  // iteration still factors afresh with partial pivoting (klu_l_factor).
  klu_l_common newton_common;
  klu_l_symbolic* newton_symbolic = nullptr;
  std::vector<SuiteSparse_long> newton_colptr, newton_rowind;

  SolverStats ida_counters() const {
    SolverStats s;
    if (!ida) return s;
    IDAGetNumSteps(ida, &s.steps);
    IDAGetNumResEvals(ida, &s.residual_evals);
    IDAGetNumJacEvals(ida, &s.jacobian_evals);
    IDAGetNumNonlinSolvIters(ida, &s.nonlinear_iterations);
    IDAGetNumErrTestFails(ida, &s.error_test_failures);
    IDAGetNumNonlinSolvConvFails(ida, &s.convergence_failures);
    if (assembly->root_count() > 0) IDAGetNumGEvals(ida, &s.root_evals);
    return s;
  }

  ~Impl() {
    if (newton_symbolic) klu_l_free_symbolic(&newton_symbolic, &newton_common);
    if (ida) IDAFree(&ida);
    if (LS) SUNLinSolFree(LS);
    if (J) SUNMatDestroy(J);
    for (N_Vector v : {y, yp, atol, id, constraints})
      if (v) N_VDestroy(v);
    if (ctx) SUNContext_Free(&ctx);
  }
};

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
  return im->klu_initialize(S);
}

// A fresh numeric factorisation (partial pivoting) on the kept analysis.
int klu_factor_again(SUNLinearSolver S, SUNMatrix A) {
  auto* content = static_cast<SUNLinearSolverContent_KLU>(S->content);
  if (content->numeric) sun_klu_free_numeric(&content->numeric, &content->common);
  content->numeric = sun_klu_factor(SUNSparseMatrix_IndexPointers(A), SUNSparseMatrix_IndexValues(A),
                                    SUNSparseMatrix_Data(A), content->symbolic, &content->common);
  content->last_flag = content->numeric ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
  return content->last_flag;
}

// KLU's refactorisation reuses the pivot sequence of the last factorisation.
// After a restart (the state may have jumped) or when a refactorisation
// fails, factor again with pivoting instead: a stale pivot sequence can meet
// an exact zero and look like a singular Jacobian.
int klu_setup_counted(SUNLinearSolver S, SUNMatrix A) {
  Simulation::Impl* im = impl_of(S);
  const bool klu = im->options->linear_solver == LinearSolver::KLU;
  const bool first = klu ? static_cast<SUNLinearSolverContent_KLU>(S->content)->first_factorize != 0 : true;
  const auto start = Clock::now();
  int flag;
  if (klu && !first && im->pivot_again) {
    flag = klu_factor_again(S, A);
    ++im->own.klu_factorizations;
  } else {
    flag = im->klu_setup(S, A);
    if (first) {
      im->own.klu_analyses += klu;
      ++im->own.klu_factorizations;
    } else {
      ++im->own.klu_refactorizations;
      if (flag != SUNLS_SUCCESS) {
        flag = klu_factor_again(S, A);
        ++im->own.klu_factorizations;
      }
    }
  }
  im->pivot_again = false;
  im->own.linear_setup_time_s += seconds_since(start);
  if (flag == SUNLS_SUCCESS) im->klu_analyzed = true;
  return flag;
}

int ida_residual(sunrealtype t, N_Vector y, N_Vector yp, N_Vector r, void* user) {
  auto* im = static_cast<Simulation::Impl*>(user);
  const auto start = Clock::now();
  double* out = N_VGetArrayPointer(r);
  im->assembly->residual(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), out);
  im->own.residual_time_s += seconds_since(start);
  const int n = im->assembly->size();
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(out[i])) return 1;  // recoverable: IDA retries with a smaller step
  return 0;
}

int ida_jacobian(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user,
                 N_Vector, N_Vector, N_Vector) {
  auto* im = static_cast<Simulation::Impl*>(user);
  const auto start = Clock::now();
  const SparsityPattern& p = im->assembly->pattern();
  const LinearSolver solver = im->options->linear_solver;
  double* values = im->csc_values.data();
  if (solver == LinearSolver::KLU) {
    // IDA zeroes the whole sparse matrix, index arrays included, before each call.
    std::copy(p.colptr.begin(), p.colptr.end(), SUNSparseMatrix_IndexPointers(J));
    std::copy(p.rowind.begin(), p.rowind.end(), SUNSparseMatrix_IndexValues(J));
    values = SUNSparseMatrix_Data(J);
  }
  std::fill(im->cj.begin(), im->cj.end(), cj);
  if (im->options->jacobian == JacobianMethod::AutomaticDifferentiation)
    im->assembly->jacobian(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), im->ones.data(), im->cj.data(), values);
  else
    im->assembly->jacobian_fd(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), im->ones.data(), im->cj.data(),
                              values, /*central=*/false);
  if (solver != LinearSolver::KLU)  // scatter the same entries into the dense or band matrix (zeroed by IDA)
    for (int64_t c = 0; c < p.cols; ++c)
      for (int64_t k = p.colptr[c]; k < p.colptr[c + 1]; ++k) {
        if (solver == LinearSolver::Dense) SM_ELEMENT_D(J, p.rowind[k], c) = values[k];
        else SM_ELEMENT_B(J, p.rowind[k], c) = values[k];
      }
  im->own.jacobian_time_s += seconds_since(start);
  return 0;
}

int ida_roots(sunrealtype t, N_Vector y, N_Vector yp, sunrealtype* g, void* user) {
  auto* im = static_cast<Simulation::Impl*>(user);
  im->assembly->roots(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), g);
  return 0;
}

void ida_error_handler(int, const char* module, const char* function, char* msg, void* user) {
  auto* im = static_cast<Simulation::Impl*>(user);
  im->last_error = std::string(module) + "/" + function + ": " + msg;
}

std::string flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string s = name ? name : std::to_string(flag);
  std::free(name);
  return s;
}

}  // namespace

// ---------------------------------------------------------------- set-up
Simulation::Simulation(Assembly& assembly, SolverOptions options)
    : assembly_(assembly), options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  if (!(options_.t_end > options_.t0))
    throw ModelError("t_end (" + std::to_string(options_.t_end) + ") must be after t0 (" +
                     std::to_string(options_.t0) + ")");
  if (options_.rtol < 0 || options_.atol <= 0) throw ModelError("tolerances must be rtol >= 0 and atol > 0");
  if (options_.klu_ordering < 0 || options_.klu_ordering > 2)
    throw ModelError("klu_ordering must be 0 (AMD), 1 (COLAMD) or 2 (natural)");
  impl_->assembly = &assembly_;
  impl_->options = &options_;
  const int n = assembly_.size();
  y_.assign(n, 0.0);
  yp_.assign(n, 0.0);
  impl_->ones.assign(n, 1.0);
  impl_->cj.assign(n, 0.0);
  const auto& leaves = assembly_.leaves();
  for (std::size_t k = 0; k < leaves.size(); ++k)
    if (leaves[k].component->checks_outputs()) checked_leaves_.push_back(static_cast<int>(k));
}

Simulation::~Simulation() {
  if (impl_ && impl_->LS) {
    std::lock_guard<std::mutex> lock(registry_mutex);
    registry().erase(impl_->LS);
  }
}

SolverStats Simulation::stats() const {
  SolverStats s = impl_->ida_before_reinit;
  s += impl_->ida_counters();
  s += impl_->own;
  return s;
}

void Simulation::initialize() {
  const auto wall = Clock::now();
  assembly_.reset_discrete(options_.t0);
  assembly_.start_values(y_.data(), yp_.data());
  for (const auto& [name, value] : options_.start_values) {
    const int k = assembly_.find(name);
    if (k < 0) throw ModelError("start value for '" + name + "': no such variable in the model");
    y_[k] = value;
  }
  t_ = options_.t0;
  stop_reason_.clear();

  // Schedules: outputs, known time events, sample instants.
  outputs_.clear();
  if (!options_.output_times.empty()) {
    for (double t : options_.output_times)
      if (t > options_.t0 && t <= options_.t_end) outputs_.push_back(t);
    std::sort(outputs_.begin(), outputs_.end());
  } else {
    const double dt = options_.output_interval > 0 ? options_.output_interval : (options_.t_end - options_.t0) / 100;
    for (long k = 1;; ++k) {
      const double t = options_.t0 + static_cast<double>(k) * dt;
      if (t >= options_.t_end - 1e-9 * dt) break;
      outputs_.push_back(t);
    }
    outputs_.push_back(options_.t_end);
  }
  next_output_ = 0;
  time_events_.clear();
  const auto& leaves = assembly_.leaves();
  leaf_time_events_.clear();
  for (const auto& L : leaves) {
    leaf_time_events_.push_back(L.component->time_events(options_.t0, options_.t_end));
    for (double t : leaf_time_events_.back())
      if (t >= options_.t0 && t < options_.t_end) time_events_.push_back(t);
  }
  std::sort(time_events_.begin(), time_events_.end());
  time_events_.erase(std::unique(time_events_.begin(), time_events_.end()), time_events_.end());
  next_time_event_ = 0;
  next_sample_.assign(leaves.size(), std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    const double period = leaves[k].component->sample_period();
    if (period <= 0) continue;
    const double offset = leaves[k].component->sample_offset();
    const double first = std::ceil((options_.t0 - offset) / period - 1e-9);
    next_sample_[k] = offset + std::max(0.0, first) * period;
  }

  // Consistent values at t0, then the events due at t0 (a sampled block's
  // first sample), then consistent values again if they changed anything.
  std::vector<char> unknown_is_y(assembly_.size());
  const auto& u = assembly_.unknowns();
  if (options_.init == InitMode::SteadyState) {
    std::vector<char> steady(u.size(), options_.steady_states.empty() ? 1 : 0);
    for (const auto& name : options_.steady_states) {
      const int k = assembly_.find(name);
      if (k < 0 || !u[k].differential)
        throw ModelError("steady-state start: '" + name + "' is not a differential variable of the model");
      steady[k] = 1;
    }
    for (std::size_t j = 0; j < u.size(); ++j) unknown_is_y[j] = !u[j].differential || steady[j];
  }
  auto steady_start = [&](const char* purpose) {
    for (std::size_t j = 0; j < u.size(); ++j)
      if (u[j].differential && unknown_is_y[j]) yp_[j] = 0.0;
    newton(unknown_is_y, purpose);
  };
  // A steady start is sought from consistent values (algebraic unknowns
  // solved for the given states): a much better guess than the raw starts.
  if (options_.init != InitMode::Given) consistent_start("initialization");
  if (options_.init == InitMode::SteadyState) {
    steady_start("steady-state initialization");
    consistent_start("initialization");
  }
  // The events due at t0 (a sampled block's first sample, a controller
  // designed for the start's operating point) may change discrete states;
  // a steady start is then sought again with them in force.
  if (handle_events_at(options_.t0, /*initial=*/true)) {
    if (options_.init == InitMode::SteadyState) steady_start("steady-state initialization after the events at t0");
    consistent_start("initialization after the events at t0");
  }
  setup_ida();
  if (options_.init != InitMode::Given) {
    const double t_ic = options_.t0 + 0.01 * (outputs_.empty() ? options_.t_end - options_.t0 : outputs_[0] - options_.t0);
    const int flag = IDACalcIC(impl_->ida, IDA_YA_YDP_INIT, t_ic);
    if (flag < 0) fail("IDACalcIC could not make the initial values consistent", flag);
    IDAGetConsistentIC(impl_->ida, impl_->y, impl_->yp);
  }
  initialized_ = true;
  impl_->own.wall_time_s += seconds_since(wall);
  emit_output(t_);
}

void Simulation::setup_ida() {
  Impl& im = *impl_;
  const int n = assembly_.size();
  if (SUNContext_Create(nullptr, &im.ctx) != 0) throw SolverError("SUNContext_Create failed", t_);
  // The N_Vectors wrap y_ and yp_, so results never need copying.
  im.y = N_VMake_Serial(n, y_.data(), im.ctx);
  im.yp = N_VMake_Serial(n, yp_.data(), im.ctx);
  // Before IDAInit: IDA's internal vectors are clones of y and inherit the compiled kernels.
  install_fast_serial_ops(im.y);
  install_fast_serial_ops(im.yp);
  im.atol = N_VNew_Serial(n, im.ctx);
  im.id = N_VNew_Serial(n, im.ctx);
  const auto& u = assembly_.unknowns();
  bool any_constraint = false;
  for (int j = 0; j < n; ++j) {
    NV_Ith_S(im.atol, j) = u[j].abs_tol > 0 ? u[j].abs_tol : options_.atol * u[j].nominal;
    NV_Ith_S(im.id, j) = u[j].differential ? 1.0 : 0.0;
    any_constraint = any_constraint || u[j].sign != Sign::None;
  }
  im.ida = IDACreate(im.ctx);
  auto check = [&](int flag, const char* what) {
    if (flag < 0) fail(std::string("IDA set-up failed in ") + what, flag);
  };
  IDASetErrHandlerFn(im.ida, ida_error_handler, &im);
  check(IDAInit(im.ida, ida_residual, t_, im.y, im.yp), "IDAInit");
  check(IDASVtolerances(im.ida, options_.rtol, im.atol), "IDASVtolerances");
  check(IDASetUserData(im.ida, &im), "IDASetUserData");
  check(IDASetId(im.ida, im.id), "IDASetId");
  if (any_constraint) {
    im.constraints = N_VNew_Serial(n, im.ctx);
    for (int j = 0; j < n; ++j) {
      double c = 0;
      switch (u[j].sign) {
        case Sign::None: c = 0; break;
        case Sign::NonNegative: c = 1; break;
        case Sign::Positive: c = 2; break;
        case Sign::NonPositive: c = -1; break;
        case Sign::Negative: c = -2; break;
      }
      NV_Ith_S(im.constraints, j) = c;
    }
    check(IDASetConstraints(im.ida, im.constraints), "IDASetConstraints");
  }
  if (assembly_.root_count() > 0) check(IDARootInit(im.ida, assembly_.root_count(), ida_roots), "IDARootInit");
  const SparsityPattern& P = assembly_.pattern();
  switch (options_.linear_solver) {
    case LinearSolver::KLU:
      im.J = SUNSparseMatrix(n, n, P.nnz(), CSC_MAT, im.ctx);
      im.LS = SUNLinSol_KLU(im.y, im.J, im.ctx);
      if (im.LS) SUNLinSol_KLUSetOrdering(im.LS, options_.klu_ordering);
      break;
    case LinearSolver::Dense:
      im.J = SUNDenseMatrix(n, n, im.ctx);
      im.LS = SUNLinSol_Dense(im.y, im.J, im.ctx);
      break;
    case LinearSolver::Band: {
      int64_t upper = 0, lower = 0;
      for (int64_t c = 0; c < P.cols; ++c)
        for (int64_t k = P.colptr[c]; k < P.colptr[c + 1]; ++k) {
          upper = std::max(upper, c - P.rowind[k]);
          lower = std::max(lower, P.rowind[k] - c);
        }
      im.J = SUNBandMatrix(n, upper, lower, im.ctx);
      im.LS = SUNLinSol_Band(im.y, im.J, im.ctx);
      break;
    }
  }
  if (!im.LS) throw SolverError("the linear solver could not be created", t_);
  im.csc_values.assign(P.nnz(), 0.0);
  {
    std::lock_guard<std::mutex> lock(registry_mutex);
    registry()[im.LS] = &im;
  }
  im.klu_initialize = im.LS->ops->initialize;
  im.klu_setup = im.LS->ops->setup;
  if (options_.linear_solver == LinearSolver::KLU) im.LS->ops->initialize = klu_initialize_keeping_analysis;
  im.LS->ops->setup = klu_setup_counted;
  check(IDASetLinearSolver(im.ida, im.LS, im.J), "IDASetLinearSolver");
  check(IDASetJacFn(im.ida, ida_jacobian), "IDASetJacFn");
  check(IDASetMaxNumSteps(im.ida, options_.max_steps), "IDASetMaxNumSteps");
  if (options_.max_step > 0) check(IDASetMaxStep(im.ida, options_.max_step), "IDASetMaxStep");
}

// ---------------------------------------------------------------- Newton
void Simulation::newton(std::vector<char> unknown_is_y, const char* purpose) {
  const int n = assembly_.size();
  const SparsityPattern& P = assembly_.pattern();
  const auto& u = assembly_.unknowns();
  std::vector<double> a(n), b(n), r(n), values(P.nnz()), dx(n), simplified(n), y0, yp0;
  for (int j = 0; j < n; ++j) {
    a[j] = unknown_is_y[j] ? 1.0 : 0.0;
    b[j] = unknown_is_y[j] ? 0.0 : 1.0;
  }
  Impl& im = *impl_;
  if (!im.newton_symbolic) {  // first call: analyse once, keep it (the pattern never changes)
    im.newton_colptr.assign(P.colptr.begin(), P.colptr.end());
    im.newton_rowind.assign(P.rowind.begin(), P.rowind.end());
    klu_l_defaults(&im.newton_common);
    im.newton_common.ordering = options_.klu_ordering == 1 ? 1 : 0;
    im.newton_symbolic = klu_l_analyze(n, im.newton_colptr.data(), im.newton_rowind.data(), &im.newton_common);
    if (!im.newton_symbolic) throw SolverError(std::string(purpose) + ": KLU analysis failed", t_);
  }
  std::vector<SuiteSparse_long>& colptr = im.newton_colptr;  // KLU takes non-const index arrays
  std::vector<SuiteSparse_long>& rowind = im.newton_rowind;
  klu_l_common& common = im.newton_common;
  klu_l_symbolic* const symbolic = im.newton_symbolic;
  klu_l_numeric* numeric = nullptr;
  auto release = [&] {  // the numeric factors are this call's; the analysis stays
    if (numeric) klu_l_free_numeric(&numeric, &common);
  };
  auto norm2 = [&](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return std::sqrt(s);
  };
  auto weight = [&](int j) {
    const double ref = unknown_is_y[j] ? y_[j] : yp_[j];
    const double atol = u[j].abs_tol > 0 ? u[j].abs_tol : options_.atol * u[j].nominal;
    return 1.0 / (std::max(options_.rtol, 1e-10) * std::abs(ref) + atol);
  };
  assembly_.residual(t_, y_.data(), yp_.data(), r.data());
  double rnorm = norm2(r);
  const int max_iterations = 50;
  for (int iteration = 0;; ++iteration) {
    if (!std::isfinite(rnorm)) {
      release();
      throw SolverError(std::string(purpose) + ": the residual is not finite at the start values; " +
                            worst_residuals(r.data(), 5),
                        t_);
    }
    if (rnorm == 0.0) break;
    if (iteration == max_iterations) {
      release();
      throw SolverError(std::string(purpose) + ": Newton did not converge in " + std::to_string(max_iterations) +
                            " iterations; " + worst_residuals(r.data(), 5),
                        t_);
    }
    assembly_.jacobian(t_, y_.data(), yp_.data(), a.data(), b.data(), values.data());
    if (numeric) klu_l_free_numeric(&numeric, &common);
    numeric = klu_l_factor(colptr.data(), rowind.data(), values.data(), symbolic, &common);
    if (!numeric || common.status == KLU_SINGULAR) {
      const long col = common.singular_col;
      std::string which = (col >= 0 && col < n) ? "'" + u[col].name + "'" : "?";
      release();
      throw SolverError(std::string(purpose) + ": the Jacobian is singular: no pivot for unknown " + which +
                            (unknown_is_y[col >= 0 && col < n ? col : 0] ? "" : " (its derivative)") +
                            "; check that it is determined by the equations and the connections",
                        t_);
    }
    dx = r;
    klu_l_solve(symbolic, numeric, n, 1, dx.data(), &common);
    ++impl_->own.ic_newton_iterations;
    // Damped step: halve until the residual norm decreases, or the
    // simplified Newton correction does (Deuflhard's natural monotonicity
    // test, affine invariant: a product row such as P = v i, badly scaled
    // against the rest, must not veto a good step by its quadratic term).
    y0 = y_;
    yp0 = yp_;
    auto wnorm = [&](const std::vector<double>& v) {
      double s = 0;
      for (int j = 0; j < n; ++j) s += (v[j] * weight(j)) * (v[j] * weight(j));
      return std::sqrt(s);
    };
    const double dx_norm = wnorm(dx);
    double lambda = 1.0, trial_norm = 0.0;
    for (int halving = 0; halving < 30; ++halving) {
      for (int j = 0; j < n; ++j) (unknown_is_y[j] ? y_[j] : yp_[j]) = (unknown_is_y[j] ? y0[j] : yp0[j]) - lambda * dx[j];
      assembly_.residual(t_, y_.data(), yp_.data(), r.data());
      trial_norm = norm2(r);
      if (std::isfinite(trial_norm)) {
        if (trial_norm <= (1.0 - 1e-4 * lambda) * rnorm) break;
        simplified = r;
        klu_l_solve(symbolic, numeric, n, 1, simplified.data(), &common);
        if (wnorm(simplified) <= (1.0 - 0.25 * lambda) * dx_norm) break;
      }
      lambda *= 0.5;
    }
    double step = 0.0;
    for (int j = 0; j < n; ++j) step = std::max(step, std::abs(lambda * dx[j]) * weight(j));
    const bool stalled = trial_norm >= 0.5 * rnorm;  // at the round-off floor
    rnorm = trial_norm;
    if (step < 1e-6 || (stalled && step < 1e-3)) break;  // steps in units of the tolerances
  }
  release();
}

std::string Simulation::worst_residuals(const double* r, int count) const {
  std::vector<int> order(assembly_.equation_count());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int i) { return std::isfinite(r[i]) ? std::abs(r[i]) : std::numeric_limits<double>::infinity(); };
  std::partial_sort(order.begin(), order.begin() + std::min<int>(count, order.size()), order.end(),
                    [&](int p, int q) { return key(p) > key(q); });
  std::ostringstream s;
  s << "largest residuals:";
  for (int k = 0; k < std::min<int>(count, order.size()); ++k)
    s << (k ? ";" : "") << " '" << assembly_.equation_names()[order[k]] << "' = " << r[order[k]];
  return s.str();
}

// ---------------------------------------------------------------- integration
void Simulation::run() { advance_to(options_.t_end); }

void Simulation::advance_to(double target) {
  if (!initialized_) initialize();
  const auto wall = Clock::now();
  Impl& im = *impl_;
  target = std::min(target, options_.t_end);
  const double eps = 1e-12 * std::max(1.0, std::abs(options_.t_end));
  while (t_ < target - eps) {
    double t_stop = target;
    if (next_time_event_ < time_events_.size()) t_stop = std::min(t_stop, time_events_[next_time_event_]);
    for (double s : next_sample_) t_stop = std::min(t_stop, s);
    if (t_stop < options_.t_end || options_.stop_at_end) IDASetStopTime(im.ida, t_stop);
    const double tout = next_output_ < outputs_.size() ? std::min(outputs_[next_output_], t_stop) : t_stop;
    double t_reached = t_;
    const int flag = IDASolve(im.ida, tout, &t_reached, im.y, im.yp, IDA_NORMAL);
    if (flag < 0) {
      im.own.wall_time_s += seconds_since(wall);
      fail("IDASolve failed", flag);
    }
    t_ = t_reached;
    if (flag == IDA_ROOT_RETURN) {
      std::vector<int> found(assembly_.root_count());
      IDAGetRootInfo(im.ida, found.data());
      const std::vector<double> before = assembly_.discrete();
      fire_roots(found);
      if (!stop_reason_.empty()) {
        emit_output(t_);  // the final state, at the stop
        for (Observer* o : observers_) o->event(t_, "stop: " + stop_reason_, y_.data());
        break;
      }
      if (assembly_.discrete() != before) reinitialize();
      continue;
    }
    if (next_output_ < outputs_.size() && t_ >= outputs_[next_output_] - eps) {
      emit_output(t_);
      ++next_output_;
    }
    if (t_ >= t_stop - eps && t_ < options_.t_end - eps) handle_events_at(t_stop, /*initial=*/false);
    if (!stop_reason_.empty()) {
      if (next_output_ == 0 || outputs_[next_output_ - 1] != t_) emit_output(t_);
      for (Observer* o : observers_) o->event(t_, "stop: " + stop_reason_, y_.data());
      break;
    }
  }
  im.own.wall_time_s += seconds_since(wall);
}

// Root events for the functions flagged in `found` (+1 rising, -1 falling).
void Simulation::fire_roots(const std::vector<int>& found) {
  for (const auto& L : assembly_.leaves())
    for (int k = 0; k < L.component->root_count(); ++k) {
      if (!found[L.root0 + k]) continue;
      EventContext ctx(t_, EventKind::Root, k, y_.data(), yp_.data(), assembly_.discrete().data() + L.discrete0,
                       L.global.data(), &stop_reason_);
      L.component->on_event(ctx);
      ++impl_->own.events;
      for (Observer* o : observers_)
        o->event(t_, "root " + std::to_string(k) + " of '" + L.component->path() + "' (" +
                         (found[L.root0 + k] > 0 ? "rising" : "falling") + ")", y_.data());
    }
}

bool Simulation::handle_events_at(double t, bool initial) {
  const double eps = 1e-12 * std::max(1.0, std::abs(t));
  const std::vector<double> before = assembly_.discrete();
  const int nr = assembly_.root_count();
  std::vector<double> g_before(nr), g_after(nr), r_before(assembly_.equation_count()), r_after(r_before.size());
  if (nr > 0) assembly_.roots(t_, y_.data(), yp_.data(), g_before.data());
  if (!initial) assembly_.residual(t_, y_.data(), yp_.data(), r_before.data());
  const auto& leaves = assembly_.leaves();
  auto notify = [&](const AtomicComponent& c, const char* what) {
    for (Observer* o : observers_) o->event(t, std::string(what) + " of '" + c.path() + "'", y_.data());
  };
  bool due_time_event = false;
  while (next_time_event_ < time_events_.size() && time_events_[next_time_event_] <= t + eps) {
    ++next_time_event_;
    due_time_event = true;
  }
  if (due_time_event)
    for (std::size_t k = 0; k < leaves.size(); ++k) {
      const auto& L = leaves[k];
      const auto& mine = leaf_time_events_[k];
      if (std::none_of(mine.begin(), mine.end(), [&](double te) { return std::abs(te - t) <= eps; })) continue;
      EventContext ctx(t, EventKind::Time, 0, y_.data(), yp_.data(), assembly_.discrete().data() + L.discrete0,
                       L.global.data(), &stop_reason_);
      L.component->on_event(ctx);
      ++impl_->own.events;
      notify(*L.component, "time event");
    }
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    if (!(next_sample_[k] <= t + eps)) continue;
    const auto& L = leaves[k];
    EventContext ctx(t, EventKind::Sample, 0, y_.data(), yp_.data(), assembly_.discrete().data() + L.discrete0,
                     L.global.data(), &stop_reason_);
    L.component->on_event(ctx);
    ++impl_->own.events;
    const double period = L.component->sample_period();
    const double n_samples = std::round((next_sample_[k] - L.component->sample_offset()) / period) + 1;
    next_sample_[k] = L.component->sample_offset() + n_samples * period;
  }
  if (assembly_.discrete() == before) return false;
  if (initial) return true;
  // An event that leaves every residual as it was (a held signal that now
  // ramps on from its present value) leaves the state consistent: the
  // integrator goes on without a restart, keeping its order and step.
  assembly_.residual(t_, y_.data(), yp_.data(), r_after.data());
  bool unchanged = true;
  const auto& after = assembly_.discrete();
  for (std::size_t k = 0; k < leaves.size() && unchanged; ++k) {
    const std::size_t d0 = leaves[k].discrete0, d1 = k + 1 < leaves.size() ? leaves[k + 1].discrete0 : after.size();
    if (!std::equal(after.begin() + d0, after.begin() + d1, before.begin() + d0))
      unchanged = leaves[k].component->continuous_events();
  }
  for (std::size_t i = 0; i < r_after.size() && unchanged; ++i)
    unchanged = std::abs(r_after[i] - r_before[i]) <= 1e-14 * (1.0 + std::abs(r_before[i]));
  if (unchanged && nr > 0) {  // and root functions IDA compares against their last values
    assembly_.roots(t_, y_.data(), yp_.data(), g_after.data());
    unchanged = g_after == g_before;
  }
  if (unchanged) return true;
  // Event iteration: the jump can carry a root function across zero (a load
  // step moving a scheduling signal past its threshold). IDA never sees
  // such a crossing, so fire it here, with the new consistent values.
  impl_->ida_before_reinit += impl_->ida_counters();
  for (int pass = 0;; ++pass) {
    consistent_start("re-initialization after an event");
    if (nr == 0 || pass == 10 || !stop_reason_.empty()) break;
    assembly_.roots(t_, y_.data(), yp_.data(), g_after.data());
    std::vector<int> crossed(nr, 0);
    bool any = false;
    for (int k = 0; k < nr; ++k)
      if ((g_before[k] > 0) != (g_after[k] > 0)) {
        crossed[k] = g_after[k] > 0 ? 1 : -1;
        any = true;
      }
    if (!any) break;
    const std::vector<double> discrete = assembly_.discrete();
    fire_roots(crossed);
    if (assembly_.discrete() == discrete) break;
    g_before = g_after;
  }
  const int flag = IDAReInit(impl_->ida, t_, impl_->y, impl_->yp);
  if (flag < 0) fail("IDAReInit failed", flag);
  impl_->pivot_again = true;
  ++impl_->own.reinits;
  return true;
}

void Simulation::reinitialize() {
  Impl& im = *impl_;
  im.ida_before_reinit += im.ida_counters();
  consistent_start("re-initialization after an event");
  const int flag = IDAReInit(im.ida, t_, im.y, im.yp);
  if (flag < 0) fail("IDAReInit failed", flag);
  im.pivot_again = true;
  ++im.own.reinits;
}

// Algebraic unknowns and differential derivatives from F = 0 at t, then the
// derivatives of the algebraic unknowns, which IDA's predictor and error
// test also use (a time-dependent algebraic variable started with y' = 0
// makes the first step fail at tight tolerances): solve once more at
// t + dt along y_d + dt y_d' and difference.
void Simulation::consistent_start(const char* purpose) {
  const auto& u = assembly_.unknowns();
  const int n = assembly_.size();
  std::vector<char> unknown_is_y(n);
  for (int j = 0; j < n; ++j) unknown_is_y[j] = !u[j].differential;
  newton(unknown_is_y, purpose);
  if (std::all_of(u.begin(), u.end(), [](const Unknown& v) { return v.differential; })) return;
  const std::vector<double> y0 = y_, yp0 = yp_;
  const double t0 = t_, dt = 1e-7 * (options_.t_end - options_.t0);
  t_ = t0 + dt;
  for (int j = 0; j < n; ++j)
    if (u[j].differential) y_[j] += dt * yp_[j];
  bool ok = true;
  try {
    newton(unknown_is_y, purpose);
  } catch (const SolverError&) {
    ok = false;  // leave y_a' = 0 rather than fail: IDA can still start, with small steps
  }
  std::vector<double> ya1 = y_;
  y_ = y0;
  yp_ = yp0;
  t_ = t0;
  if (ok)
    for (int j = 0; j < n; ++j)
      if (!u[j].differential) yp_[j] = (ya1[j] - y0[j]) / dt;
}

namespace {
// Collects one component's output warnings into the Simulation's list, each
// (component, key) once.
class WarningCollector : public OutputWarnings {
 public:
  WarningCollector(std::vector<SimulationWarning>& list, const AtomicComponent& c, double t)
      : list_(list), component_(c), t_(t) {}
  bool wants(const char* key) const override {
    for (const SimulationWarning& w : list_)
      if (w.key == key && w.component == path()) return false;
    return true;
  }
  void warn(const char* key, const std::string& message) override {
    if (wants(key)) list_.push_back({t_, path(), key, message});
  }

 private:
  const std::string& path() const {
    if (path_.empty()) path_ = component_.path();
    return path_;
  }
  std::vector<SimulationWarning>& list_;
  const AtomicComponent& component_;
  double t_;
  mutable std::string path_;
};
}  // namespace

void Simulation::emit_output(double t) {
  const auto& leaves = assembly_.leaves();
  for (int k : checked_leaves_) {
    WarningCollector sink(warnings_, *leaves[k].component, t);
    assembly_.check_output(leaves[k], t, y_.data(), yp_.data(), sink);
  }
  for (Observer* o : observers_) o->output(t, y_.data(), yp_.data());
}

void Simulation::fail(const std::string& what, int flag) {
  Impl& im = *impl_;
  const int n = assembly_.size();
  const auto& u = assembly_.unknowns();
  std::ostringstream msg;
  double t_fail = t_;
  if (im.ida) IDAGetCurrentTime(im.ida, &t_fail);
  msg << what << " at t = " << t_fail << " s: " << flag_name(flag);
  if (!im.last_error.empty()) msg << " (" << im.last_error << ")";
  if (im.LS && options_.linear_solver == LinearSolver::KLU && (flag == IDA_LSETUP_FAIL || flag == IDA_LSOLVE_FAIL || flag == IDA_CONV_FAIL)) {
    const auto* common = SUNLinSol_KLUGetCommon(im.LS);
    if (common && common->status == KLU_SINGULAR && common->singular_col >= 0 && common->singular_col < n)
      msg << "; KLU found the Jacobian singular at unknown '" << u[common->singular_col].name << "'";
  }
  if (im.ida && n > 0) {
    N_Vector ewt = N_VClone(im.y), ele = N_VClone(im.y);
    if (IDAGetErrWeights(im.ida, ewt) == IDA_SUCCESS && IDAGetEstLocalErrors(im.ida, ele) == IDA_SUCCESS) {
      std::vector<int> order(n);
      std::iota(order.begin(), order.end(), 0);
      auto err = [&](int j) { return std::abs(NV_Ith_S(ele, j) * NV_Ith_S(ewt, j)); };
      const int shown = std::min(n, 5);
      std::partial_sort(order.begin(), order.begin() + shown, order.end(), [&](int p, int q) { return err(p) > err(q); });
      msg << "; largest weighted local errors:";
      for (int k = 0; k < shown; ++k) msg << (k ? "," : "") << " '" << u[order[k]].name << "' (" << err(order[k]) << ")";
    }
    N_VDestroy(ewt);
    N_VDestroy(ele);
    std::vector<double> r(n);
    assembly_.residual(t_, y_.data(), yp_.data(), r.data());
    msg << "; at the last accepted state, " << worst_residuals(r.data(), 3);
  }
  throw SolverError(msg.str(), t_fail);
}

}  // namespace fchps
