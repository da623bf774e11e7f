#include "fchps/framework/solver_settings.hpp"

namespace fchps {

const Fields<SolverOptions>& solver_fields() {
  static const Fields<SolverOptions> fields = [] {
    using O = SolverOptions;
    Fields<O> f;
    const double horizon = 1e12;  // s: beyond any physical run, finite
    f.real("t0_s", &O::t0, "s", Range::closed(-horizon, horizon), "start time")
        .real("t_end_s", &O::t_end, "s", Range::closed(-horizon, horizon), "end time")
        .real("output_interval_s", &O::output_interval, "s", Range::closed(0, horizon),
              "time between output rows (0: 100 rows over the run)")
        .integer("output_steps", &O::output_steps, 0, 1000000000L,
                 "also a row on every k-th accepted integrator step (0: off; 1: every step)")
        .real("dense_window_s", &O::dense_window, "s", Range::closed(0, horizon),
              "after each discontinuity, rows every dense_interval_s for this long (0: off)")
        .real("dense_interval_s", &O::dense_interval, "s", Range::closed(0, horizon),
              "time between the rows after a discontinuity")
        .real("rtol", &O::rtol, "1", Range::closed(0, 1), "relative tolerance of the integrator")
        .real("atol", &O::atol, "1", Range::closed(0, 1e6),
              "absolute tolerance, times each variable's nominal value")
        .real("max_step_s", &O::max_step, "s", Range::closed(0, horizon), "largest step (0: no limit)")
        .integer("max_steps", &O::max_steps, 1, 1000000000L, "most integrator steps between two outputs")
        .integer("jacobian_reuse_steps", &O::jacobian_reuse_steps, 0, 1000000L,
                 "form a Jacobian asked for at a new c_j from the last one and its dF/dy' when that one is at most "
                 "this many steps old (0: evaluate every time; AD Jacobians with KLU)")
        .real("step_growth_max", &O::step_growth_max, "1", Range::closed(1, 1e6),
              "largest factor a step may grow by after an accepted step")
        .real("step_hold_min", &O::step_hold_min, "1", Range::closed(0, 1),
              "the step shrinks when its ideal ratio h_new/h falls to this")
        .real("step_hold_max", &O::step_hold_max, "1", Range::closed(1, 1e6),
              "the step grows when its ideal ratio h_new/h reaches this")
        .choice("init", &O::init, {"consistent", "steady", "given"},
                "initialisation: keep differential states / steady state / trust the start values")
        .texts("steady_states", &O::steady_states,
               "differential states at rest at a steady start (names; empty: all)")
        .choice("jacobian", &O::jacobian, {"ad", "fd"}, "Jacobian: automatic differentiation or finite differences")
        .choice("linear_solver", &O::linear_solver, {"klu", "dense", "band"},
                "linear solver (dense and band only to measure what sparsity buys)")
        .choice("klu_ordering", &O::klu_ordering, {"amd", "colamd", "natural"}, "KLU's fill-reducing ordering")
        .flag("reuse_klu_analysis", &O::reuse_klu_analysis, "keep KLU's symbolic analysis across re-initialisations");
    f.check([](const O& o, const Where& where) {
      if (!(o.t_end > o.t0)) where.fail("t_end_s", "= " + number_text(o.t_end) + " s must lie after t0_s = " +
                                                     number_text(o.t0) + " s");
      if (o.dense_window > 0 && !(o.dense_interval > 0))
        where.fail("dense_interval_s", "must be positive when dense_window_s = " + number_text(o.dense_window) + " s");
      if (o.dense_window > 0 && o.dense_window / o.dense_interval > 1e6)
        where.fail("dense_interval_s", "= " + number_text(o.dense_interval) + " s would write more than 1e6 rows after each discontinuity");
      if (o.step_growth_max < o.step_hold_max)
        where.fail("step_growth_max", "= " + number_text(o.step_growth_max) + " is below step_hold_max = " +
                                          number_text(o.step_hold_max) + ": a step could then grow by less than the ratio that lets it grow");
      if (o.rtol == 0 && o.atol == 0) where.fail("atol", "and rtol are both 0: the error test needs one of them");
    });
    return f;
  }();
  return fields;
}

SolverOptions solver_options(double t_end, double output_interval, double rtol, double atol) {
  SolverOptions o;
  o.t_end = t_end;
  o.output_interval = output_interval;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

void read_solver_settings(const GivenValues& given, SolverOptions& options) {
  solver_fields().read(given, options, "run.");
  // An output interval replaces explicit output times.
  if (given.has("run.output_interval_s")) options.output_times.clear();
}

}  // namespace fchps
