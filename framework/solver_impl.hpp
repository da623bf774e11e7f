// The SUNDIALS objects and counters of one Simulation, shared by the files
// that implement it (internal to the framework):
//   solver.cpp         the IDA driver: set-up, the callbacks, integration, failures in words
//   solver_klu.cpp     the patch of IDA's linear-solver ops table (KLU analysis kept, counted set-ups)
//   solver_events.cpp  the event scheduler: outputs, time and sample instants, roots, restarts
//   initial_newton.cpp the initialisation's Newton method with its own KLU
#pragma once

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "fchps/framework/initial_newton.hpp"
#include "fchps/framework/kept_pivot_lu.hpp"
#include "fchps/framework/solver.hpp"

namespace fchps {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Adds the time since its construction to `total` however the scope is
// left: a failure thrown from an event handler still counts its run's time.
class TimedInto {
 public:
  explicit TimedInto(double& total) : total_(total) {}
  TimedInto(const TimedInto&) = delete;
  TimedInto& operator=(const TimedInto&) = delete;
  ~TimedInto() { total_ += seconds_since(start_); }

 private:
  double& total_;
  const Clock::time_point start_ = Clock::now();
};

struct Simulation::Impl {
  Assembly* assembly = nullptr;
  const SolverOptions* options = nullptr;
  SUNContext ctx = nullptr;
  void* ida = nullptr;
  N_Vector y = nullptr, yp = nullptr, atol = nullptr, id = nullptr, constraints = nullptr;
  N_Vector y_between = nullptr, yp_between = nullptr;  // output times inside a step (step output)
  SUNMatrix J = nullptr;
  SUNLinearSolver LS = nullptr;
  std::vector<double> ones, cj;  // Jacobian seeds: a_j = 1, b_j = cj
  // The last evaluated Jacobian at kept_cj and its mass part dF/dy', with
  // IDA's step and convergence-failure counts and our restart count then
  // (SolverOptions::jacobian_reuse_steps).
  std::vector<double> kept_jacobian, kept_mass;
  double kept_cj = 0.0;
  long kept_step = 0, kept_conv_fails = 0, kept_reinits = -1;
  std::vector<double> csc_values;  // for the dense and band solvers: CSC values, then scattered
  SolverStats ida_before_reinit;  // IDA's counters reset at IDAReInit: keep the sums
  SolverStats own;                // counters and timers kept by fchps itself
  std::string last_error;
  // The linear solver's own ops, called by the wrappers of solver_klu.cpp.
  int (*klu_initialize)(SUNLinearSolver) = nullptr;
  int (*klu_setup)(SUNLinearSolver, SUNMatrix) = nullptr;
  int (*klu_solve)(SUNLinearSolver, SUNMatrix, N_Vector, N_Vector, realtype) = nullptr;
  KeptPivotLU kept_lu;  // KLU's last pivoting factorisation, refactorised and solved by our loops
  bool klu_analyzed = false;
  bool pivot_again = false;  // after a restart: the next factorisation pivots afresh unless kept_lu serves
  long conv_fails_at_setup = 0;  // IDA's Newton convergence failures at the last linear-solver setup
  std::unique_ptr<InitialNewton> newton;
  NewtonCounts newton_counts;  // reported as SolverStats::ic_newton_iterations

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
    newton.reset();
    if (ida) IDAFree(&ida);
    if (LS) SUNLinSolFree(LS);
    if (J) SUNMatDestroy(J);
    for (N_Vector v : {y, yp, atol, id, constraints, y_between, yp_between})
      if (v) N_VDestroy(v);
    if (ctx) SUNContext_Free(&ctx);
  }
};

// solver_klu.cpp: registers the simulation of im.LS and wraps its set-up
// (counted; a fresh pivoting factorisation after a restart) and, for KLU,
// its initialisation (the symbolic analysis kept across IDAReInit).
void patch_linear_solver_ops(Simulation::Impl& im);
// Forgets im.LS (before the solver object is freed).
void unregister_linear_solver(SUNLinearSolver LS);

}  // namespace fchps
