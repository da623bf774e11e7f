// Robertson kinetics through the framework against the SUNDIALS reference
// output (examples/ida/serial/idaRoberts_klu.out, v6.4.1): same settings,
// y' given at t0, no IDACalcIC, roots g1 = y1 - 1e-4 and g2 = y3 - 0.01.
#include <gtest/gtest.h>

#include "fchps/components/reference/robertson.hpp"
#include "support.hpp"
#include "fchps/systems/circuits.hpp"

namespace fchps {
namespace {

struct Row { double t, y1, y2, y3; };
const Row kOutputs[] = {
    {4.0e-01, 9.8517e-01, 3.3864e-05, 1.4794e-02}, {4.0e+00, 9.0553e-01, 2.2406e-05, 9.4452e-02},
    {4.0e+01, 7.1579e-01, 9.1838e-06, 2.8420e-01}, {4.0e+02, 4.5044e-01, 3.2218e-06, 5.4956e-01},
    {4.0e+03, 1.8320e-01, 8.9444e-07, 8.1680e-01}, {4.0e+04, 3.8992e-02, 1.6221e-07, 9.6101e-01},
    {4.0e+05, 4.9369e-03, 1.9842e-08, 9.9506e-01}, {4.0e+06, 5.1693e-04, 2.0688e-09, 9.9948e-01},
    {4.0e+07, 5.2043e-05, 2.0818e-10, 9.9995e-01}, {4.0e+08, 5.2113e-06, 2.0845e-11, 9.9999e-01},
    {4.0e+09, 5.2515e-07, 2.1006e-12, 1.0000e+00}, {4.0e+10, 5.1251e-08, 2.0500e-13, 1.0000e+00},
};
const Row kRoots[] = {{2.6402e-01, 9.8997e-01, 3.4706e-05, 1.0000e-02},
                      {2.0801e+07, 1.0000e-04, 4.0004e-10, 9.9990e-01}};

TEST(Robertson, MatchesSundialsReferenceTable) {
  auto sc = testing::prepare("robertson");
  auto run = testing::simulate(std::move(sc.build.model), sc.build.options, {"y1", "y2", "y3"});
  const auto& t = run.times();
  ASSERT_EQ(t.size(), 13u);  // t0 and the 12 output times
  const auto y1 = run.column("y1"), y2 = run.column("y2"), y3 = run.column("y3");
  for (int k = 0; k < 12; ++k) {
    SCOPED_TRACE("t = " + std::to_string(kOutputs[k].t));
    EXPECT_NEAR(t[k + 1], kOutputs[k].t, 1e-9 * kOutputs[k].t);
    EXPECT_LT(testing::relative_error(y1[k + 1], kOutputs[k].y1), 1e-3);
    EXPECT_LT(testing::relative_error(y2[k + 1], kOutputs[k].y2), 1e-3);
    EXPECT_LT(testing::relative_error(y3[k + 1], kOutputs[k].y3), 1e-3);
  }
  const auto& events = run.recorder->events();
  ASSERT_EQ(events.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(testing::relative_error(events[k].t, kRoots[k].t), 1e-3);
    EXPECT_LT(testing::relative_error(events[k].values[0], kRoots[k].y1), 1e-3);
    EXPECT_LT(testing::relative_error(events[k].values[1], kRoots[k].y2), 1e-3);
    EXPECT_LT(testing::relative_error(events[k].values[2], kRoots[k].y3), 1e-3);
  }
  EXPECT_NE(events[0].description.find("root 1"), std::string::npos);  // g2 first
  EXPECT_NE(events[1].description.find("falling"), std::string::npos);  // g1 = y1 - 1e-4 falls
  // With an exact Jacobian the step sequence is SUNDIALS' own.
  const SolverStats st = run.simulation->stats();
  EXPECT_EQ(st.steps, 375);
  EXPECT_EQ(st.jacobian_evals, 54);
}

// A run at the reference's rtol 1e-4 matches its table to 1e-3 wherever y1
// lies above the absolute tolerance's reach.
void expect_within_1e3_of_the_table(const testing::Run& run) {
  const auto y1 = run.column("y1"), y3 = run.column("y3");
  for (int k = 0; k < 12; ++k) {
    SCOPED_TRACE("t = " + std::to_string(kOutputs[k].t));
    if (kOutputs[k].y1 > 1e-5) {
      EXPECT_LT(testing::relative_error(y1[k + 1], kOutputs[k].y1), 1e-3);
    }
    EXPECT_LT(testing::relative_error(y3[k + 1], kOutputs[k].y3), 1e-3);
  }
}

// The step-size adaptivity settings reach IDA: faster growth with a narrow
// hold band takes fewer steps and still matches the reference table (rtol
// 1e-4) to 1e-3 wherever y1 lies above the absolute tolerance's reach; no
// growth beyond BDF's start takes four times the steps.
TEST(Robertson, StepGrowthSettingsChangeTheSteps) {
  auto run_with = [](double growth, double hold_min, double hold_max) {
    auto sc = testing::prepare("robertson");
    SolverOptions o = sc.build.options;
    o.step_growth_max = growth;
    o.step_hold_min = hold_min;
    o.step_hold_max = hold_max;
    return testing::simulate(std::move(sc.build.model), o, {"y1", "y3"});
  };
  const auto fast = run_with(10.0, 0.8, 1.2);
  EXPECT_LT(fast.simulation->stats().steps, 350);  // 319 against IDA's 375
  expect_within_1e3_of_the_table(fast);
  EXPECT_GT(run_with(1.0, 1.0, 1.0).simulation->stats().steps, 1000);  // 1 497
}

// Jacobians formed from the kept one and its mass part when IDA asks only
// because cj changed: some are, the solution still matches the reference
// table to the tolerance's accuracy, and without the setting none are.
TEST(Robertson, JacobiansFormedFromTheKeptPartsKeepTheSolution) {
  auto run_with = [](long reuse_steps) {
    auto sc = testing::prepare("robertson");
    SolverOptions o = sc.build.options;
    o.jacobian_reuse_steps = reuse_steps;
    return testing::simulate(std::move(sc.build.model), o, {"y1", "y3"});
  };
  const auto kept = run_with(20), fresh = run_with(0);
  const SolverStats& s = kept.simulation->stats();
  EXPECT_GT(s.jacobian_reuses, 0);
  EXPECT_LT(s.jacobian_reuses, s.jacobian_evals);
  EXPECT_EQ(fresh.simulation->stats().jacobian_reuses, 0);
  expect_within_1e3_of_the_table(kept);
}

TEST(Robertson, MassIsConservedAlongTheTrajectory) {
  auto sc = testing::prepare("robertson");
  auto run = testing::simulate(std::move(sc.build.model), sc.build.options, {"y1", "y2", "y3"});
  const auto y1 = run.column("y1"), y2 = run.column("y2"), y3 = run.column("y3");
  for (std::size_t k = 0; k < y1.size(); ++k) EXPECT_NEAR(y1[k] + y2[k] + y3[k], 1.0, 1e-12);
}

}  // namespace
}  // namespace fchps
