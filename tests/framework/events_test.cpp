// Events: sampled blocks (zero-order hold), state events by root finding,
// time events, and the cost of restarts (KLU analysis kept).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support.hpp"
#include "fchps/systems/circuits.hpp"

namespace fchps {
namespace {

using testing::tight;

// The rc_pi system by hand: between samples the source holds u_k, so the
// capacitor relaxes exactly: v_(k+1) = u_k + (v_k - u_k) exp(-Ts / RC).
TEST(SampledPI, RegulatesRCExactlyAsTheHandComputedRecursion) {
  const double Ts = 0.05, tau = 1e3 * 1e-3, Kp = 0.5, Ki = 2.0, setpoint = 5.0, u_min = 0, u_max = 12;
  auto run = testing::simulate(build_rc_sampled_pi(), tight(8.0, Ts), {"c.v", "pi.u"});
  const auto v = run.column("c.v");
  const auto& t = run.times();
  double vk = 0, integral = 0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    ASSERT_NEAR(t[k], k * Ts, 1e-12);
    EXPECT_NEAR(v[k], vk, 1e-7) << "at sample " << k;
    const double e = setpoint - vk;
    const double candidate = integral + Ts * e;
    const double unclamped = Kp * e + Ki * candidate;
    const double u = std::clamp(unclamped, u_min, u_max);
    if (!((unclamped > u_max && e > 0) || (unclamped < u_min && e < 0))) integral = candidate;
    vk = u + (vk - u) * std::exp(-Ts / tau);
  }
  EXPECT_NEAR(v.back(), setpoint, 0.02);  // and it settles at the set-point (underdamped, ~8 s)
}

TEST(SampledPI, RestartsKeepTheKluAnalysis) {
  auto keep = testing::simulate(build_rc_sampled_pi(), tight(1.0, 0.05), {"c.v"});
  SolverOptions redo_options = tight(1.0, 0.05);
  redo_options.reuse_klu_analysis = false;
  auto redo = testing::simulate(build_rc_sampled_pi(), redo_options, {"c.v"});
  const SolverStats a = keep.simulation->stats(), b = redo.simulation->stats();
  EXPECT_GE(a.reinits, 19);  // 20 samples in (0, 1): every one moves the held output
  EXPECT_EQ(a.klu_analyses, 1);
  EXPECT_EQ(b.klu_analyses, b.reinits + 1);
  // Same trajectory either way.
  const auto va = keep.column("c.v"), vb = redo.column("c.v");
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t k = 0; k < va.size(); ++k) EXPECT_NEAR(va[k], vb[k], 1e-8);
}

// A thermostat: x' = -x + 10 m, the heater m switches off when x rises
// through 6 and on when x falls through 4 (two roots, hysteresis).
class Thermostat : public Atomic<Thermostat> {
 public:
  explicit Thermostat(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.Thermostat"; }
  Var x = variable("x");
  template <class T> void equations(Local<T>& e) const { e[heat] = e.der(x) + e(x) - 10.0 * e(heater); }
  int root_count() const override { return 2; }
  void roots(const Local<double>& e, double* g) const override {
    g[0] = e(heater) > 0.5 ? e(x) - 6.0 : 1.0;  // armed only while heating
    g[1] = e(heater) < 0.5 ? e(x) - 4.0 : 1.0;  // armed only while cooling
  }
  void on_event(EventContext& ctx) const override { ctx.set(heater, ctx.which == 0 ? 0.0 : 1.0); }
  Eq heat = equation("heat");
  Discrete heater = discrete("heater", 1.0);
};

TEST(StateEvents, ThermostatSwitchesAtAnalyticTimes) {
  SolverOptions o = tight(3.0, 0.1);
  auto run = testing::simulate(std::make_unique<Thermostat>("thermostat"), o, {"x"});
  const auto& ev = run.recorder->events();
  ASSERT_GE(ev.size(), 3u);
  const double t1 = std::log(10.0 / 4.0);  // 10 (1 - e^-t) = 6
  const double t2 = t1 + std::log(1.5);    // 6 e^-(t - t1) = 4
  const double t3 = t2 + std::log(1.5);    // 10 - 6 e^-(t - t2) = 6
  EXPECT_NEAR(ev[0].t, t1, 1e-7);
  EXPECT_NEAR(ev[1].t, t2, 1e-7);
  EXPECT_NEAR(ev[2].t, t3, 1e-7);
  EXPECT_NEAR(ev[0].values[0], 6.0, 1e-7);
  EXPECT_NEAR(ev[1].values[0], 4.0, 1e-7);
}

// The thermostat's exact trajectory from x = 0, heater on: phases of
// ln(10/4), then ln(1.5) each, alternately cooling to 4 and heating to 6.
double thermostat_x(double t) {
  double start = 0.0, x0 = 0.0;
  bool heating = true;
  for (double length = std::log(2.5);; length = std::log(1.5)) {
    if (t <= start + length) {
      const double decay = std::exp(-(t - start));
      return heating ? 10.0 - (10.0 - x0) * decay : x0 * decay;
    }
    start += length;
    x0 = heating ? 6.0 : 4.0;
    heating = !heating;
  }
}

// Step output (run.output_steps): every accepted step is a row, the output
// times a step passes are interpolated in it, and every row is the exact
// trajectory to the tolerance.
TEST(OutputModes, StepOutputRecordsEveryStepAndStillEveryOutputTime) {
  SolverOptions o = tight(3.0, 0.1);
  o.output_steps = 1;
  auto run = testing::simulate(std::make_unique<Thermostat>("thermostat"), o, {"x"});
  const auto& t = run.times();
  const auto x = run.column("x");
  auto fixed = testing::simulate(std::make_unique<Thermostat>("thermostat"), tight(3.0, 0.1), {"x"});
  // Each scheduled time is still there, at the same value.
  for (std::size_t k = 0; k < fixed.times().size(); ++k) {
    const double tk = fixed.times()[k];
    const auto at = std::find_if(t.begin(), t.end(), [&](double s) { return std::abs(s - tk) < 1e-12; });
    ASSERT_NE(at, t.end()) << "output time " << tk << " missing";
    EXPECT_NEAR(x[at - t.begin()], fixed.column("x")[k], 1e-8) << tk;
  }
  // And the steps in between: about one row per accepted step.
  const long steps = run.simulation->stats().steps;
  EXPECT_GT(static_cast<long>(t.size()), static_cast<long>(fixed.times().size()) + steps / 2);
  EXPECT_LE(static_cast<long>(t.size()), static_cast<long>(fixed.times().size()) + steps + 1);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (k > 0) {
      EXPECT_GT(t[k], t[k - 1]) << "rows out of order at " << k;
    }
    EXPECT_NEAR(x[k], thermostat_x(t[k]), 1e-7) << "t = " << t[k];
  }
  // Every 4th step: a quarter of the step rows.
  o.output_steps = 4;
  auto thinned = testing::simulate(std::make_unique<Thermostat>("thermostat"), o, {"x"});
  const double step_rows = double(t.size() - fixed.times().size());
  const double thinned_rows = double(thinned.times().size() - fixed.times().size());
  EXPECT_NEAR(thinned_rows, step_rows / 4, 0.1 * step_rows / 4 + 3);
}

// Dense output (run.dense_window_s, run.dense_interval_s): after each
// discontinuity (here each switch of the thermostat) rows every interval for
// the window, on the exact trajectory.
TEST(OutputModes, DenseOutputAfterEachDiscontinuity) {
  SolverOptions o = tight(3.0, 0.5);
  o.dense_window = 0.05;
  o.dense_interval = 0.01;
  auto run = testing::simulate(std::make_unique<Thermostat>("thermostat"), o, {"x"});
  const auto& t = run.times();
  const auto x = run.column("x");
  const auto& ev = run.recorder->events();
  ASSERT_GE(ev.size(), 3u);
  for (const auto& e : ev) {
    if (e.t > 3.0 - 0.05) continue;
    for (int j = 1; j <= 5; ++j) {
      const double tj = e.t + 0.01 * j;
      const auto at = std::find_if(t.begin(), t.end(), [&](double s) { return std::abs(s - tj) < 1e-9; });
      ASSERT_NE(at, t.end()) << "no row " << j << " after the event at " << e.t;
      EXPECT_NEAR(x[at - t.begin()], thermostat_x(tj), 1e-7) << tj;
    }
  }
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GT(t[k], t[k - 1]);
  // The rows without dense output plus 5 after each switch before the end.
  auto plain = testing::simulate(std::make_unique<Thermostat>("thermostat"), tight(3.0, 0.5), {"x"});
  std::size_t switches = 0;
  for (const auto& e : ev) switches += e.t <= 3.0 - 0.05 ? 1 : 0;
  EXPECT_EQ(switches, 6u);
  EXPECT_EQ(t.size(), plain.times().size() + 5 * switches);
}

TEST(TimeEvents, StepSwitchesExactlyAtItsTime) {
  auto run = testing::simulate(build_rlc_step(), tight(2e-3, 1e-4), {"step.y", "c.v"});
  const auto y = run.column("step.y");
  const auto& t = run.times();
  for (std::size_t k = 0; k < t.size(); ++k) {
    // The output at the step time is the left limit; after it, the new value.
    const double expected = t[k] <= 1e-3 + 1e-15 ? 0.0 : 1.0;
    EXPECT_DOUBLE_EQ(y[k], expected) << "t = " << t[k];
  }
  EXPECT_EQ(run.simulation->stats().reinits, 1);
  const auto& ev = run.recorder->events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_DOUBLE_EQ(ev[0].t, 1e-3);
}

// x' = 1 from x = 0; at x = 0.25 the component finds that it cannot go on.
class GivesUp : public Atomic<GivesUp> {
 public:
  explicit GivesUp(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.GivesUp"; }
  Var x = variable("x");
  template <class T> void equations(Local<T>& e) const { e[rate] = e.der(x) - 1.0; }
  int root_count() const override { return 1; }
  void roots(const Local<double>& e, double* g) const override { g[0] = e(x) - 0.25; }
  void on_event(EventContext& ctx) const override {
    throw ComponentError("'" + path() + "' gave up at x = " + std::to_string(ctx(x)), ctx.t);
  }
  Eq rate = equation("rate");
};

TEST(StateEvents, AComponentErrorIsReportedAsASolverFailureWithItsTime) {
  try {
    testing::simulate(std::make_unique<GivesUp>("quitter"), tight(1.0, 0.1), {"x"});
    FAIL() << "the component's error should end the run";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("gave up at x = 0.25"), std::string::npos) << e.what();
    EXPECT_NEAR(e.time, 0.25, 1e-8);
  }
}

// The same, but the failure comes from a library the component calls (an
// EKF update, a Riccati solver): a plain exception that knows no block.
class Blunt : public Atomic<Blunt> {
 public:
  explicit Blunt(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.Blunt"; }
  Var x = variable("x");
  template <class T> void equations(Local<T>& e) const { e[rate] = e.der(x) - 1.0; }
  int root_count() const override { return 1; }
  void roots(const Local<double>& e, double* g) const override { g[0] = e(x) - 0.25; }
  void on_event(EventContext&) const override {
    if (thrown_as_component_error) throw ComponentError("no gain", 0.25);
    throw std::runtime_error("innovation covariance is not positive definite");
  }
  bool thrown_as_component_error = false;
  Eq rate = equation("rate");
};

TEST(StateEvents, AFailureFromInsideAComponentNamesTheComponent) {
  for (const bool as_component_error : {false, true}) {
    auto sys = std::make_unique<Composite>("sys");
    auto& inner = sys->add<Composite>("estimator");
    inner.add<Blunt>("filter").thrown_as_component_error = as_component_error;
    try {
      testing::simulate(std::move(sys), tight(1.0, 0.1), {"estimator.filter.x"});
      FAIL() << "the component's failure should end the run";
    } catch (const SolverError& e) {
      const std::string what = e.what();
      const std::string expected = as_component_error ? "'estimator.filter' (test.Blunt): no gain"
                                                      : "'estimator.filter' (test.Blunt): innovation covariance is not "
                                                        "positive definite at t = 0.25";
      EXPECT_EQ(what.rfind(expected, 0), 0u) << what;
      EXPECT_NEAR(e.time, 0.25, 1e-8);
    }
  }
  // A message that names its component already is left as it is.
  try {
    auto sys = std::make_unique<Composite>("sys");
    sys->add<GivesUp>("quitter");
    testing::simulate(std::move(sys), tight(1.0, 0.1), {"quitter.x"});
    FAIL();
  } catch (const SolverError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("'quitter' gave up at x = 0.25", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace fchps
