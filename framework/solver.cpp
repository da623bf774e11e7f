// The IDA driver of a Simulation: set-up of IDA with the linear solver,
// the residual/Jacobian/root callbacks, consistent initial values, the
// integration loop between stops, statistics, and failures in words (the
// worst local errors and residuals by name). The KLU ops patch, the event
// scheduler and the initialisation's Newton method are in solver_klu.cpp,
// solver_events.cpp and initial_newton.cpp (see solver_impl.hpp).
#include "fchps/framework/solver.hpp"

#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <numeric>
#include <sstream>

#include "fchps/framework/interrupt.hpp"
#include "fchps/framework/serial_vector_ops.hpp"
#include "fchps/framework/solver_impl.hpp"

namespace fchps {

static_assert(sizeof(sunindextype) == sizeof(int64_t), "fchps expects 64-bit SUNDIALS indices");
static_assert(sizeof(SuiteSparse_long) == sizeof(int64_t), "fchps expects 64-bit KLU indices");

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
  jacobian_reuses += o.jacobian_reuses;
  reinits += o.reinits;
  events += o.events;
  ic_newton_iterations += o.ic_newton_iterations;
  wall_time_s += o.wall_time_s;
  residual_time_s += o.residual_time_s;
  jacobian_time_s += o.jacobian_time_s;
  linear_setup_time_s += o.linear_setup_time_s;
  return *this;
}

namespace {

// IDA's error weights w_i = 1 / (rtol |y_i| + atol_i) in one pass over the
// vectors, where IDA's own takes three (abs, linear sum, inverse); the same
// arithmetic, so the same weights. -1 (IDA stops) where a sum is not positive.
int error_weights(N_Vector y, N_Vector w, void* user) {
  auto* im = static_cast<Simulation::Impl*>(user);
  return fchps::error_weights(im->options->rtol, y, im->atol, w) ? 0 : -1;
}

int ida_residual(sunrealtype t, N_Vector y, N_Vector yp, N_Vector r, void* user) {
  if (stop_requested()) return -1;  // unrecoverable: IDASolve returns at once (advance_to says why)
  auto* im = static_cast<Simulation::Impl*>(user);
  const auto start = Clock::now();
  double* out = N_VGetArrayPointer(r);
  im->assembly->residual(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), out);
  im->own.residual_time_s += seconds_since(start);
  // A non-finite row is recoverable: IDA retries with a smaller step.
  return all_finite(out, im->assembly->size()) ? 0 : 1;
}

// IDA zeroes the Jacobian before each evaluation (SUNMatZero). The sparse
// matrix's own zero clears its index arrays too (in Debian's unoptimised
// SUNDIALS, 4 % of sim1), which the fixed pattern would then rewrite every
// time. Ours leaves the matrix as it is: the pattern is written once, and
// every Jacobian (Assembly::jacobian and jacobian_fd) clears and writes
// all the values itself.
int keep_sparse_pattern(SUNMatrix) { return SUNMAT_SUCCESS; }

// SolverOptions::jacobian_reuse_steps: IDA asks for a new Jacobian when cj
// has changed by more than a quarter, every 20 steps, and after a
// convergence failure. For the first of these the kept parts give the new
// Jacobian exactly in cj and as old in y as IDA's own reuse would keep it.
void kept_or_new_jacobian(Simulation::Impl& im, double t, double cj, const double* y, const double* yp,
                          double* values) {
  long step = 0, conv_fails = 0;
  IDAGetNumSteps(im.ida, &step);
  IDAGetNumNonlinSolvConvFails(im.ida, &conv_fails);
  const std::size_t nnz = im.kept_jacobian.size();
  if (im.kept_reinits == im.own.reinits && conv_fails == im.kept_conv_fails && step >= im.kept_step &&
      step - im.kept_step < im.options->jacobian_reuse_steps) {
    const double dcj = cj - im.kept_cj;
    for (std::size_t k = 0; k < nnz; ++k) values[k] = im.kept_jacobian[k] + dcj * im.kept_mass[k];
    ++im.own.jacobian_reuses;
    return;
  }
  im.assembly->jacobian(t, y, yp, im.ones.data(), im.cj.data(), values);
  im.assembly->mass_matrix(t, y, yp, im.kept_mass.data());
  std::copy(values, values + nnz, im.kept_jacobian.begin());
  im.kept_cj = cj;
  im.kept_step = step;
  im.kept_conv_fails = conv_fails;
  im.kept_reinits = im.own.reinits;
}

int ida_jacobian(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user,
                 N_Vector, N_Vector, N_Vector) {
  auto* im = static_cast<Simulation::Impl*>(user);
  const auto start = Clock::now();
  const SparsityPattern& p = im->assembly->pattern();
  const LinearSolver solver = im->options->linear_solver;
  double* values = im->csc_values.data();
  if (solver == LinearSolver::KLU) values = SUNSparseMatrix_Data(J);  // the pattern is in place (keep_sparse_pattern)
  std::fill(im->cj.begin(), im->cj.end(), cj);
  if (im->options->jacobian == JacobianMethod::AutomaticDifferentiation && solver == LinearSolver::KLU &&
      im->options->jacobian_reuse_steps > 0)
    kept_or_new_jacobian(*im, t, cj, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), values);
  else if (im->options->jacobian == JacobianMethod::AutomaticDifferentiation)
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
  assembly_.forget_constant_parts();  // parameters may have changed since the last run
  impl_->newton = std::make_unique<InitialNewton>(assembly_, options_.klu_ordering);
  const int n = assembly_.size();
  y_.assign(n, 0.0);
  yp_.assign(n, 0.0);
  impl_->ones.assign(n, 1.0);
  impl_->cj.assign(n, 0.0);
  if (options_.jacobian_reuse_steps > 0) {
    impl_->kept_jacobian.assign(static_cast<std::size_t>(assembly_.pattern().nnz()), 0.0);
    impl_->kept_mass.assign(impl_->kept_jacobian.size(), 0.0);
  }
  const auto& leaves = assembly_.leaves();
  for (std::size_t k = 0; k < leaves.size(); ++k)
    if (leaves[k].component->checks_outputs()) checked_leaves_.push_back(static_cast<int>(k));
  for (const auto& u : assembly_.unknowns()) {
    range_min_.push_back(u.min);
    range_max_.push_back(u.max);
  }
}

Simulation::~Simulation() {
  if (impl_ && impl_->LS) unregister_linear_solver(impl_->LS);
}

SolverStats Simulation::stats() const {
  SolverStats s = impl_->ida_before_reinit;
  s += impl_->ida_counters();
  s += impl_->own;
  s.ic_newton_iterations += impl_->newton_counts.iterations;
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
  schedule();  // outputs, known time events, sample instants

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
  check_physical_range("after the initialisation");
  emit_output(t_);
}

void Simulation::check_physical_range(const char* when) const {
  // One branch-free pass (a NaN fails it too); the unknown is looked up only when one is out.
  if (count_outside(y_.data(), range_min_.data(), range_max_.data(), static_cast<long>(y_.size())) == 0) return;
  const auto& u = assembly_.unknowns();
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double v = y_[k];
    if (v >= u[k].min && v <= u[k].max) continue;
    std::ostringstream msg;
    msg << "'" << u[k].name << "' = " << v << " " << u[k].unit << " left its physical range [" << u[k].min << ", "
        << u[k].max << "] at t = " << t_ << " s (" << when << ")";
    throw SolverError(msg.str(), t_);
  }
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
  check(IDASetUserData(im.ida, &im), "IDASetUserData");
  check(IDAWFtolerances(im.ida, error_weights), "IDAWFtolerances");  // rtol and im.atol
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
      if (im.J) {
        std::copy(P.colptr.begin(), P.colptr.end(), SUNSparseMatrix_IndexPointers(im.J));
        std::copy(P.rowind.begin(), P.rowind.end(), SUNSparseMatrix_IndexValues(im.J));
        im.J->ops->zero = keep_sparse_pattern;
      }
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
  patch_linear_solver_ops(im);
  check(IDASetLinearSolver(im.ida, im.LS, im.J), "IDASetLinearSolver");
  check(IDASetJacFn(im.ida, ida_jacobian), "IDASetJacFn");
  check(IDASetMaxNumSteps(im.ida, options_.max_steps), "IDASetMaxNumSteps");
  if (options_.max_step > 0) check(IDASetMaxStep(im.ida, options_.max_step), "IDASetMaxStep");
  check(IDASetEtaMax(im.ida, options_.step_growth_max), "IDASetEtaMax");
  check(IDASetEtaFixedStepBounds(im.ida, options_.step_hold_min, options_.step_hold_max), "IDASetEtaFixedStepBounds");
}

// ---------------------------------------------------------------- initialisation
void Simulation::newton(const std::vector<char>& unknown_is_y, const char* purpose) {
  impl_->newton->solve(t_, y_, yp_, unknown_is_y, options_.rtol, options_.atol, purpose, impl_->newton_counts);
}

// Algebraic unknowns and differential derivatives from F = 0 at t, then the
// derivatives of the algebraic unknowns, which IDA's predictor and error
// test also use (a time-dependent algebraic variable started with y' = 0
// makes the first step fail at tight tolerances). Along t + dt, y_d + dt y_d'
// the residual changes by dr; the unknowns (y_a, y_d') change by -J^-1 dr to
// first order, J the Newton's last Jacobian, so y_a' = -(J^-1 dr)_a / dt:
// two residuals and one solve with the kept factors, not a second Newton.
void Simulation::consistent_start(const char* purpose) {
  const auto& u = assembly_.unknowns();
  const int n = assembly_.size();
  std::vector<char> unknown_is_y(n);
  for (int j = 0; j < n; ++j) unknown_is_y[j] = !u[j].differential;
  newton(unknown_is_y, purpose);
  if (std::all_of(u.begin(), u.end(), [](const Unknown& v) { return v.differential; })) return;
  const double dt = 1e-7 * (options_.t_end - options_.t0);
  std::vector<double> r0(n), dr(n), y1 = y_;
  for (int j = 0; j < n; ++j)
    if (u[j].differential) y1[j] += dt * yp_[j];
  assembly_.residual(t_, y_.data(), yp_.data(), r0.data());
  assembly_.residual(t_ + dt, y1.data(), yp_.data(), dr.data());
  for (int j = 0; j < n; ++j) dr[j] -= r0[j];
  impl_->newton_counts.residual_evals += 2;
  // Else y_a' stays as it is: IDA can still start, with small steps.
  if (std::all_of(dr.begin(), dr.end(), [](double v) { return std::isfinite(v); }) &&
      impl_->newton->solve_linear(t_, y_, yp_, unknown_is_y, dr))
    for (int j = 0; j < n; ++j)
      if (!u[j].differential) yp_[j] = -dr[j] / dt;
  impl_->newton->forget_factors();  // until the next start: no memory held for nothing
}

// ---------------------------------------------------------------- integration
void Simulation::run() { advance_to(options_.t_end); }

void Simulation::advance_to(double target) {
  if (!initialized_) initialize();
  const TimedInto timed(impl_->own.wall_time_s);
  Impl& im = *impl_;
  target = std::min(target, options_.t_end);
  const double eps = 1e-12 * std::max(1.0, std::abs(options_.t_end));
  while (t_ < target - eps) {
    if (stop_requested()) {
      interrupted_ = true;
      break;
    }
    double t_stop = target;
    if (next_time_event_ < time_events_.size()) t_stop = std::min(t_stop, time_events_[next_time_event_]);
    for (double s : next_sample_) t_stop = std::min(t_stop, s);
    if (t_stop < options_.t_end || options_.stop_at_end) IDASetStopTime(im.ida, t_stop);
    // Step output takes one step per call (IDA_ONE_STEP) and interpolates the
    // output times it passes; otherwise IDA stops at each output time.
    const bool by_step = options_.output_steps > 0;
    const double tout =
        by_step || next_output_ >= outputs_.size() ? t_stop : std::min(outputs_[next_output_], t_stop);
    double t_reached = t_;
    const int flag = IDASolve(im.ida, tout, &t_reached, im.y, im.yp, by_step ? IDA_ONE_STEP : IDA_NORMAL);
    if (flag < 0 && stop_requested()) {
      interrupted_ = true;  // the state stays at the last output: nothing half-written
      break;
    }
    if (flag < 0) fail("IDASolve failed", flag);
    if (by_step) emit_outputs_within_step(t_, t_reached);
    t_ = t_reached;
    if (by_step && flag != IDA_ROOT_RETURN && ++steps_since_output_ >= options_.output_steps) {
      steps_since_output_ = 0;
      const bool scheduled_here = next_output_ < outputs_.size() && t_ >= outputs_[next_output_] - eps;
      if (!scheduled_here && t_ != last_output_t_ && t_ <= options_.t_end + eps) emit_output(t_);
    }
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


void Simulation::emit_outputs_within_step(double t_from, double t_to) {
  Impl& im = *impl_;
  const double eps = 1e-12 * std::max(1.0, std::abs(options_.t_end));
  while (next_output_ < outputs_.size() && outputs_[next_output_] > t_from + eps &&
         outputs_[next_output_] < t_to - eps) {
    const double t = outputs_[next_output_++];
    if (!im.y_between) {
      im.y_between = N_VClone(im.y);
      im.yp_between = N_VClone(im.y);
    }
    // Within the last step IDA's interpolating polynomial is the solution's own order.
    if (IDAGetDky(im.ida, t, 0, im.y_between) < 0 || IDAGetDky(im.ida, t, 1, im.yp_between) < 0)
      fail("IDAGetDky failed at an output time inside a step", -1);
    emit_output(t, N_VGetArrayPointer(im.y_between), N_VGetArrayPointer(im.yp_between));
  }
}

void Simulation::add_dense_outputs(double t) {
  if (!(options_.dense_window > 0 && options_.dense_interval > 0) || t >= options_.t_end) return;
  // Only after a discontinuity, a rare event: allocating here is fine.
  std::vector<double> dense;
  const double end = std::min(t + options_.dense_window, options_.t_end);
  for (long k = 1;; ++k) {
    const double tk = t + static_cast<double>(k) * options_.dense_interval;
    if (tk > end) break;
    dense.push_back(tk);
  }
  const auto first = outputs_.begin() + static_cast<std::ptrdiff_t>(next_output_);
  std::vector<double> merged;
  merged.reserve(static_cast<std::size_t>(outputs_.end() - first) + dense.size());
  std::merge(first, outputs_.end(), dense.begin(), dense.end(), std::back_inserter(merged));
  const double eps = 1e-9 * options_.dense_interval;
  merged.erase(std::unique(merged.begin(), merged.end(), [eps](double a, double b) { return b - a < eps; }),
               merged.end());
  outputs_.erase(first, outputs_.end());
  outputs_.insert(outputs_.end(), merged.begin(), merged.end());
}

void Simulation::emit_output(double t, const double* y, const double* yp) {
  last_output_t_ = t;
  if (initialized_) check_physical_range("at an output");
  const auto& leaves = assembly_.leaves();
  for (int k : checked_leaves_) {
    WarningCollector sink(warnings_, *leaves[k].component, t);
    assembly_.check_output(leaves[k], t, y, yp, sink);
  }
  for (Observer* o : observers_) o->output(t, y, yp);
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
    msg << "; at the last accepted state, " << worst_residuals(assembly_, r.data(), 3);
  }
  throw SolverError(msg.str(), t_fail);
}

}  // namespace fchps
