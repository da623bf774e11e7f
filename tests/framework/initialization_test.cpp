// Consistent and steady-state initialisation, and what a failure says.
#include <gtest/gtest.h>

#include <cmath>

#include "support.hpp"
#include "fchps/systems/circuits.hpp"

namespace fchps {
namespace {

TEST(Initialization, ConsistentStartSolvesAlgebraicUnknownsAndDerivatives) {
  auto model = build_rc_charge();
  Assembly a(*model);
  SolverOptions o;
  o.t_end = 1.0;
  Simulation sim(a, o);
  sim.initialize();
  // v_C(0) = 0 is kept; the network then puts 10 V across R: i = 10 mA, dv/dt = i / C = 10 V/s.
  EXPECT_NEAR(sim.y()[a.find("c.v")], 0.0, 1e-15);
  EXPECT_NEAR(sim.y()[a.find("r.p.i")], 0.01, 1e-12);
  EXPECT_NEAR(sim.yp()[a.find("c.v")], 10.0, 1e-9);
  EXPECT_NEAR(sim.y()[a.find("source.p.v")], 10.0, 1e-12);
}

TEST(Initialization, SteadyStateStartHoldsStill) {
  SolverOptions o;
  o.t_end = 2.0;
  o.output_interval = 0.5;
  o.init = InitMode::SteadyState;
  auto run = testing::simulate(build_rc_charge(), o, {"c.v", "r.p.i"});
  for (double v : run.column("c.v")) EXPECT_NEAR(v, 10.0, 1e-9);  // charged, no current
  for (double i : run.column("r.p.i")) EXPECT_NEAR(i, 0.0, 1e-12);
}

TEST(Initialization, SteadyStateOfChosenStatesOnly) {
  // RLC at rest in the inductor (di/dt = 0) but with the capacitor at its start value.
  auto model = build_rlc_step();
  model->set_parameter("c.v_start", 0.4);
  Assembly a(*model);
  SolverOptions o;
  o.t_end = 1e-4;
  o.init = InitMode::SteadyState;
  o.steady_states = {"l.i"};
  Simulation sim(a, o);
  sim.initialize();
  EXPECT_NEAR(sim.y()[a.find("c.v")], 0.4, 1e-12);
  EXPECT_NEAR(sim.yp()[a.find("l.i")], 0.0, 1e-9);
  // di/dt = 0 means v_L = 0: the source (0 V before the step) = R i + v_C, so i = -0.4 A.
  EXPECT_NEAR(sim.y()[a.find("l.i")], -0.4, 1e-9);
  o.steady_states = {"r.p.v"};
  Simulation bad(a, o);
  try {
    bad.initialize();
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("'r.p.v' is not a differential variable"), std::string::npos) << e.what();
  }
}

// x^2 + 1 = 0 has no real root: Newton must give up and name the equation.
class NoRoot : public Atomic<NoRoot> {
 public:
  explicit NoRoot(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.NoRoot"; }
  Var x = variable("x", {.start = 0.3});
  template <class T> void equations(Local<T>& e) const { e[impossible] = e(x) * e(x) + 1.0; }
  Eq impossible = equation("impossible");
};

TEST(Initialization, FailureNamesTheWorstEquations) {
  NoRoot m("m");
  Assembly a(m);
  Simulation sim(a, SolverOptions{});
  try {
    sim.initialize();
    FAIL();
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("initialization"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'impossible'"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace fchps
