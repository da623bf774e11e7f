// Time integration of an Assembly with SUNDIALS IDA and the KLU sparse
// direct solver: consistent initialisation, time/sample/state events,
// outputs streamed to observers, statistics and failures in words.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fchps/framework/assembly.hpp"

namespace fchps {

// A solver failure, with the time, the IDA/KLU flag and the variables or
// equations that were worst, by name; or a component's ComponentError,
// with its message and time.
class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, double t) : std::runtime_error(what), time(t) {}
  double time;
};

enum class InitMode {
  Consistent,   // keep differential states, solve algebraic unknowns and y'
  SteadyState,  // y' = 0 for the chosen (default: all) differential states
  Given,        // trust the components' y and y' (as the SUNDIALS examples do)
};
enum class JacobianMethod { AutomaticDifferentiation, ColoredFiniteDifferences };
// KLU is the product; dense and band LU exist to measure what sparsity buys.
enum class LinearSolver { KLU, Dense, Band };

struct SolverOptions {
  double t0 = 0.0;
  double t_end = 1.0;
  double output_interval = 0.0;      // 0: 100 intervals over [t0, t_end]
  std::vector<double> output_times;  // explicit output times (override the interval)
  // Fast transients: also an output row on every output_steps-th accepted
  // integrator step (0: off), and, for dense_window after each discontinuity
  // (an event that changes the model), rows every dense_interval (0: off).
  long output_steps = 0;
  double dense_window = 0.0, dense_interval = 0.0;
  double rtol = 1e-6;
  double atol = 1e-8;  // absolute tolerance = atol * nominal, unless a variable sets abs_tol
  double max_step = 0.0;  // 0: no limit
  // Step-size adaptivity, IDA's own by default: after an accepted step with
  // ideal ratio eta = h_new / h, the step is kept while step_hold_min < eta <
  // step_hold_max, grows by at most step_growth_max once eta reaches
  // step_hold_max, and shrinks once eta falls to step_hold_min. Faster growth
  // takes fewer steps after restarts but is less robust (bench/results/profile.md).
  double step_growth_max = 2.0;
  double step_hold_min = 1.0, step_hold_max = 2.0;
  long max_steps = 500000;
  // When IDA asks for a new Jacobian dF/dy + cj dF/dy' only because cj has
  // changed (the step size: after every restart it doubles about ten
  // times), form it from the last evaluated one and its mass part dF/dy',
  // exact in cj, if that one is at most jacobian_reuse_steps steps old and no
  // convergence failure or restart came since (0: evaluate every time). IDA
  // itself keeps an iteration matrix up to 20 steps. KLU with the AD
  // Jacobian only; the finite-difference, dense and band paths ignore it.
  long jacobian_reuse_steps = 0;
  InitMode init = InitMode::Consistent;
  std::vector<std::string> steady_states;  // for SteadyState; empty = all differential states
  // Start values by name that replace the components' own (a warm start,
  // e.g. from the solution of a sub-system); applied before initialisation.
  std::vector<std::pair<std::string, double>> start_values;
  LinearSolver linear_solver = LinearSolver::KLU;
  int klu_ordering = 0;                    // 0 AMD, 1 COLAMD, 2 natural
  JacobianMethod jacobian = JacobianMethod::AutomaticDifferentiation;
  bool reuse_klu_analysis = true;  // keep KLU's symbolic analysis across IDAReInit
  // Stop exactly at t_end (IDASetStopTime) instead of stepping past it and
  // interpolating. Keep on for models that must not be evaluated beyond
  // t_end; the SUNDIALS reference examples run with it off.
  bool stop_at_end = true;
};

struct SolverStats {
  long steps = 0, residual_evals = 0, jacobian_evals = 0, nonlinear_iterations = 0;
  long error_test_failures = 0, convergence_failures = 0, root_evals = 0;
  long klu_analyses = 0, klu_factorizations = 0, klu_refactorizations = 0;
  long reinits = 0, events = 0, ic_newton_iterations = 0;
  long jacobian_reuses = 0;  // of jacobian_evals, formed from the kept parts (jacobian_reuse_steps)
  double wall_time_s = 0.0, residual_time_s = 0.0, jacobian_time_s = 0.0, linear_setup_time_s = 0.0;
  SolverStats& operator+=(const SolverStats& o);
};

// A component's warning about the results (AtomicComponent::check_output):
// the first output time it was seen at, the component's path, its key and message.
struct SimulationWarning {
  double t;
  std::string component, key, message;
};

// Receives results as they are produced.
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void output(double t, const double* y, const double* yp) = 0;
  // An event was handled at t; y is the state just before it took effect.
  virtual void event(double t, const std::string& description, const double* y) {
    (void)t; (void)description; (void)y;
  }
};

class Simulation {
 public:
  Simulation(Assembly& assembly, SolverOptions options);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void add_observer(Observer* observer) { observers_.push_back(observer); }
  // Consistent initial values at t0 (also called by run() when needed).
  void initialize();
  // Integrates to t_end. Throws SolverError; observers keep what was produced.
  void run();
  // Integrates up to t (no further than t_end), handling the events on the way.
  void advance_to(double t);

  double time() const { return t_; }
  // Why the run ended before t_end (an event's stop request), or empty.
  const std::string& stop_reason() const { return stop_reason_; }
  // True if a stop was requested from outside (framework/interrupt.hpp) and the run ended there.
  bool interrupted() const { return interrupted_; }
  // The components' output warnings, each (component, key) once, in the order first seen.
  const std::vector<SimulationWarning>& warnings() const { return warnings_; }
  const std::vector<double>& y() const { return y_; }
  const std::vector<double>& yp() const { return yp_; }
  SolverStats stats() const;
  const Assembly& assembly() const { return assembly_; }
  const SolverOptions& options() const { return options_; }

  struct Impl;  // solver_impl.hpp

 private:
  // solver.cpp: the IDA driver.
  void setup_ida();
  // Newton solve F = 0 at t_ for the unknowns chosen per column
  // (unknown_is_y[j]: y_j, else y'_j; initial_newton.hpp). Throws
  // SolverError with the worst equations by name.
  void newton(const std::vector<char>& unknown_is_y, const char* purpose);
  void consistent_start(const char* purpose);
  void emit_output(double t) { emit_output(t, y_.data(), yp_.data()); }
  void emit_output(double t, const double* y, const double* yp);
  // Step output: the output times inside the step just taken, interpolated.
  void emit_outputs_within_step(double t_from, double t_to);
  // Dense output: rows every dense_interval for dense_window after t.
  void add_dense_outputs(double t);
  // A state outside its physical range (VarOptions::min, max) is a failure naming it.
  void check_physical_range(const char* when) const;
  [[noreturn]] void fail(const std::string& what, int flag);
  // solver_events.cpp: the event scheduler.
  void schedule();  // output times, time events and sample instants from t0
  // Runs the time and sample events due at t; true if they changed a discrete state.
  bool handle_events_at(double t, bool initial);
  void reinitialize();
  void fire_roots(const std::vector<int>& found);

  Assembly& assembly_;
  SolverOptions options_;
  std::vector<Observer*> observers_;
  std::vector<double> y_, yp_;
  double t_ = 0.0;
  bool initialized_ = false;
  std::vector<double> outputs_;  // remaining output times
  std::size_t next_output_ = 0;
  long steps_since_output_ = 0;  // step output: accepted steps since the last step row
  double last_output_t_ = -1e300;
  std::vector<double> time_events_;                 // all breakpoints, sorted
  std::vector<std::vector<double>> leaf_time_events_;  // each component's own
  std::size_t next_time_event_ = 0;
  std::vector<double> next_sample_;  // per leaf, +inf if not sampled
  std::string stop_reason_;
  bool interrupted_ = false;
  std::vector<SimulationWarning> warnings_;
  std::vector<int> checked_leaves_;  // leaves whose checks_outputs() is true
  std::vector<double> range_min_, range_max_;  // each unknown's physical range, flat for the check at every output
  std::unique_ptr<Impl> impl_;
};

}  // namespace fchps
