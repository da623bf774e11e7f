// Control blocks: outputs and discrete updates.
#include <gtest/gtest.h>

#include <map>

#include "fchps/components/control/sampled_pi.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/framework/assembly.hpp"

namespace fchps::control {
namespace {

TEST(Step, OutputFollowsItsDiscreteState) {
  Step s("s", 2.0, 0.5, 1.0);
  Assembly a = Assembly::isolated(s);
  std::vector<double> y(a.size(), 1.0), yp(a.size(), 0.0), r(1);
  a.residual(0.0, y.data(), yp.data(), r.data());
  EXPECT_DOUBLE_EQ(r[0], 0.0);  // offset 1 before the step
  EXPECT_EQ(s.time_events(0.0, 1.0), std::vector<double>{0.5});
  std::vector<int32_t> global{0};
  EventContext ctx(0.5, EventKind::Time, 0, y.data(), yp.data(), a.discrete().data(), global.data());
  s.on_event(ctx);
  a.residual(0.5, y.data(), yp.data(), r.data());
  EXPECT_DOUBLE_EQ(r[0], 1.0 - 3.0);  // offset + height = 3
}

TEST(SampledPI, UpdateWithLimitsAndAntiWindup) {
  SampledPI pi("pi", 2.0, 10.0, 0.1, -1.0, 5.0);
  Assembly a = Assembly::isolated(pi);
  const int ref = a.find("reference"), meas = a.find("measurement");
  std::vector<double> y(a.size(), 0.0), yp(a.size(), 0.0);
  auto sample = [&](double r, double m) {
    y[ref] = r;
    y[meas] = m;
    std::vector<int32_t> global(a.size());
    for (int k = 0; k < a.size(); ++k) global[k] = k;
    EventContext ctx(0.0, EventKind::Sample, 0, y.data(), yp.data(), a.discrete().data(), global.data());
    pi.on_event(ctx);
    return std::pair(a.discrete()[0], a.discrete()[1]);  // (integral, held output)
  };
  auto [i1, u1] = sample(1.0, 0.5);  // e = 0.5: I = 0.05, u = 1 + 0.5 = 1.5
  EXPECT_DOUBLE_EQ(i1, 0.05);
  EXPECT_DOUBLE_EQ(u1, 1.5);
  auto [i2, u2] = sample(4.0, 0.0);  // e = 4: u = 8 + 10 * 0.45 > 5: clamp, keep I
  EXPECT_DOUBLE_EQ(i2, 0.05);
  EXPECT_DOUBLE_EQ(u2, 5.0);
  auto [i3, u3] = sample(0.0, 0.25);  // e = -0.25 leaves saturation: integrate again
  EXPECT_DOUBLE_EQ(i3, 0.025);
  EXPECT_DOUBLE_EQ(u3, -0.5 + 0.25);
  auto [i4, u4] = sample(0.0, 2.0);  // e = -2 drives below u_min: clamp, keep I
  EXPECT_DOUBLE_EQ(i4, 0.025);
  EXPECT_DOUBLE_EQ(u4, -1.0);
  EXPECT_THROW(SampledPI("bad", 1, 1, 0.1, 2.0, 1.0), ModelError);
  EXPECT_THROW(SampledPI("bad", 1, 1, -0.1, 0.0, 1.0), ModelError);
}

TEST(Constant, HoldsItsValue) {
  Constant k("k", 3.5);
  Assembly a = Assembly::isolated(k);
  std::vector<double> y{3.5}, yp{0.0}, r(1);
  a.residual(0.0, y.data(), yp.data(), r.data());
  EXPECT_DOUBLE_EQ(r[0], 0.0);
}

}  // namespace
}  // namespace fchps::control

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "fchps/components/control/continuous.hpp"
#include "fchps/components/control/math.hpp"
#include "fchps/components/control/nonlinear.hpp"
#include "fchps/components/control/profiles.hpp"
#include "fchps/components/control/sampled.hpp"
#include "support.hpp"

namespace fchps::control {
namespace {

using testing::tight;

double residual_of(const AtomicComponent& c, const std::map<std::string, double>& x, int row = 0) {
  return testing::local_residuals(c, x).at(row);
}

TEST(StaticBlocks, GainSumProductFunctionTable) {
  EXPECT_DOUBLE_EQ(residual_of(Gain("g", 2.5), {{"u", 2.0}, {"y", 5.0}}), 0.0);
  Sum sum("s", {1.0, -1.0, 0.5});
  EXPECT_DOUBLE_EQ(residual_of(sum, {{"u0", 3.0}, {"u1", 1.0}, {"u2", 4.0}, {"y", 4.0}}), 0.0);
  EXPECT_DOUBLE_EQ(residual_of(Product("p"), {{"u1", 3.0}, {"u2", -2.0}, {"y", -6.0}}), 0.0);
  auto cube = [](auto u) { return u * u * u; };
  EXPECT_DOUBLE_EQ(residual_of(StaticFunction<decltype(cube)>("f", cube), {{"u", 2.0}, {"y", 8.0}}), 0.0);
  Table table("t", {0.0, 1.0, 3.0}, {1.0, 2.0, -1.0});
  EXPECT_DOUBLE_EQ(residual_of(table, {{"u", 2.0}, {"y", 0.5}}), 0.0);    // midway 2 -> -1
  EXPECT_DOUBLE_EQ(residual_of(table, {{"u", -5.0}, {"y", 1.0}}), 0.0);   // held below
  EXPECT_DOUBLE_EQ(residual_of(table, {{"u", 9.0}, {"y", -1.0}}), 0.0);   // held above
  EXPECT_THROW(Table("bad", {0.0, 0.0}, {1.0, 2.0}), ModelError);
  EXPECT_THROW(Sum("bad", {}), ModelError);
}

TEST(Saturation, ClampsBothSides) {
  Saturation s("s", -1.0, 2.0);
  EXPECT_DOUBLE_EQ(residual_of(s, {{"u", 5.0}, {"y", 2.0}}), 0.0);
  EXPECT_DOUBLE_EQ(residual_of(s, {{"u", -5.0}, {"y", -1.0}}), 0.0);
  EXPECT_DOUBLE_EQ(residual_of(s, {{"u", 0.5}, {"y", 0.5}}), 0.0);
  EXPECT_THROW(Saturation("bad", 1.0, 1.0), ModelError);
}

// Drives `block` (input u, output y) with a signal source and records y.
template <class Block, class Source>
testing::Run drive(std::unique_ptr<Composite> m, Source& source, Block& block, double t_end, double dt) {
  m->connect(source.y, block.u);
  return testing::simulate(std::move(m), tight(t_end, dt), {"block.y"});
}

TEST(Integrator, IntegratesAConstant) {
  auto m = std::make_unique<Composite>("m");
  auto& k = m->add<Constant>("k", 3.0);
  auto& block = m->add<Integrator>("block", 0.5, 1.0);
  auto run = drive<Integrator, Constant>(std::move(m), k, block, 2.0, 0.5);
  const auto y = run.column("block.y");
  for (std::size_t i = 0; i < y.size(); ++i) EXPECT_NEAR(y[i], 1.0 + 1.5 * run.times()[i], 1e-9);
}

TEST(FirstOrderLag, StepResponse) {
  auto m = std::make_unique<Composite>("m");
  auto& step = m->add<Step>("step", 1.0, 0.0);
  auto& block = m->add<FirstOrderLag>("block", 2.0, 0.25);
  auto run = drive<FirstOrderLag, Step>(std::move(m), step, block, 1.0, 0.05);
  const auto y = run.column("block.y");
  for (std::size_t i = 1; i < y.size(); ++i)
    EXPECT_LT(testing::relative_error(y[i], 2.0 * (1 - std::exp(-run.times()[i] / 0.25))), 1e-7);
}

TEST(RateLimiter, RisesAtItsSlope) {
  auto m = std::make_unique<Composite>("m");
  auto& step = m->add<Step>("step", 1.0, 0.0);
  auto& block = m->add<RateLimiter>("block", 2.0, 3.0, 1e-4);
  auto run = drive<RateLimiter, Step>(std::move(m), step, block, 1.0, 0.05);
  const auto y = run.column("block.y");
  const auto& t = run.times();
  for (std::size_t i = 0; i < y.size(); ++i) {
    // Slope 2 until it reaches the input (t = 0.5), then follows with lag T_f = 1e-4.
    const double expected = t[i] < 0.5 ? 2.0 * t[i] : 1.0;
    EXPECT_NEAR(y[i], expected, 2.1e-4) << "t = " << t[i];
  }
}

// PI on a first-order plant T x' + x = u with a set-point the actuator can reach,
// then with one it cannot: back-calculation keeps the integral bounded.
TEST(PI, RegulatesAndDoesNotWindUp) {
  auto build = [](double setpoint) {
    auto m = std::make_unique<Composite>("m");
    auto& r = m->add<Constant>("r", setpoint);
    auto& pi = m->add<PI>("pi", 2.0, 4.0, 0.0, 3.0);
    auto& plant = m->add<FirstOrderLag>("plant", 1.0, 0.5);
    m->connect(r.y, pi.reference);
    m->connect(plant.y, pi.measurement);
    m->connect(pi.u, plant.u);
    return m;
  };
  auto ok = testing::simulate(build(2.0), tight(10.0, 0.5), {"plant.y", "pi.u", "pi.I"});
  EXPECT_NEAR(ok.column("plant.y").back(), 2.0, 1e-6);  // zero steady-state error
  auto sat = testing::simulate(build(5.0), tight(10.0, 0.5), {"plant.y", "pi.u", "pi.I"});
  EXPECT_NEAR(sat.column("pi.u").back(), 3.0, 1e-9);      // pinned at u_max
  EXPECT_NEAR(sat.column("plant.y").back(), 3.0, 1e-4);   // the plant gives what it can
  // Back-calculation equilibrium: Ki e + (u_max - Kp e - I) / T_t = 0 with T_t = Kp/Ki = 0.5, e = 2:
  // I = u_max - Kp e + Ki T_t e = 3 - 4 + 4 = 3 (bounded, instead of growing without limit).
  EXPECT_NEAR(sat.column("pi.I").back(), 3.0, 1e-3);
}

TEST(ZeroOrderHold, HoldsTheSampledValue) {
  auto m = std::make_unique<Composite>("m");
  auto& ramp = m->add<PiecewiseLinear>("ramp", std::vector<double>{0.0, 10.0}, std::vector<double>{0.0, 10.0});
  auto& block = m->add<ZeroOrderHold>("block", 0.3);
  auto run = drive<ZeroOrderHold, PiecewiseLinear>(std::move(m), ramp, block, 2.0, 0.1);
  const auto y = run.column("block.y");
  const auto& t = run.times();
  for (std::size_t i = 0; i < y.size(); ++i) {
    // Outputs at sample instants show the value held before the sample (left limit).
    const double k = std::ceil(t[i] / 0.3 - 1e-9) - 1;
    EXPECT_NEAR(y[i], t[i] < 1e-12 ? 0.0 : 0.3 * k, 1e-9) << "t = " << t[i];
  }
}

TEST(GaussianNoise, SeededAndDistributedAsAdvertised) {
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double x = gaussian_sample(7, k);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_LT(std::abs(mean), 4.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 0.05);
  EXPECT_EQ(gaussian_sample(7, 123), gaussian_sample(7, 123));
  EXPECT_NE(gaussian_sample(7, 123), gaussian_sample(8, 123));
  // As a block: y = u + sigma n_k, reproducible across runs.
  auto run_once = [] {
    auto m = std::make_unique<Composite>("m");
    auto& k = m->add<Constant>("k", 1.0);
    auto& block = m->add<GaussianNoise>("block", 0.1, 0.1, 42);
    return drive<GaussianNoise, Constant>(std::move(m), k, block, 1.0, 0.05).column("block.y");
  };
  const auto a = run_once(), b = run_once();
  EXPECT_EQ(a, b);
  EXPECT_NEAR(a[3], 1.0 + 0.1 * gaussian_sample(42, 1), 1e-12);  // t = 0.15: sample k = 1 (t = 0.1) held
}

TEST(SignalRecorder, LogsEachSample) {
  auto m = std::make_unique<Composite>("m");
  auto& ramp = m->add<PiecewiseLinear>("ramp", std::vector<double>{0.0, 1.0}, std::vector<double>{0.0, 2.0});
  auto& rec = m->add<SignalRecorder>("rec", 0.25);
  m->connect(ramp.y, rec.u);
  auto run = testing::simulate(std::move(m), tight(1.0, 0.5), {"ramp.y"});  // keeps the model alive
  ASSERT_EQ(rec.samples().size(), 4u);  // t = 0, 0.25, 0.5, 0.75 (t_end itself ends the run)
  for (const auto& [t, v] : rec.samples()) EXPECT_NEAR(v, 2.0 * t, 1e-9);
}

TEST(Profiles, PiecewiseConstantAndLinearInlineAndFromCsv) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto good = dir / "fchps_profile.csv", bad = dir / "fchps_profile_bad.csv";
  std::ofstream(good) << "time_s,P_W\n0,10\n1,20\n3,0\n";
  std::ofstream(bad) << "t,v\n0,1\n1;x\n";
  auto m = std::make_unique<Composite>("m");
  m->add<Constant>("dummy", 0.0);
  m->add<PiecewiseConstant>("pc", std::vector<double>{0.0, 1.0, 3.0}, std::vector<double>{10.0, 20.0, 0.0});
  auto lin = PiecewiseLinear::from_csv("pl", good.string());
  EXPECT_EQ(lin->time_events(0, 5), (std::vector<double>{0.0, 1.0, 3.0}));
  auto run = testing::simulate(std::move(m), tight(4.0, 0.5), {"pc.y"});
  // Outputs every 0.5 s; at a breakpoint the output is the left limit.
  const std::vector<double> expected{10, 10, 10, 20, 20, 20, 20, 0, 0};
  const auto y = run.column("pc.y");
  ASSERT_EQ(y.size(), expected.size());
  for (std::size_t i = 0; i < y.size(); ++i) EXPECT_DOUBLE_EQ(y[i], expected[i]) << "t = " << run.times()[i];
  auto m2 = std::make_unique<Composite>("m2");
  m2->add<Constant>("dummy", 0.0);
  m2->add<PiecewiseLinear>("pl", std::vector<double>{0.0, 1.0, 3.0}, std::vector<double>{10.0, 20.0, 0.0});
  auto run2 = testing::simulate(std::move(m2), tight(4.0, 0.5), {"pl.y"});
  const auto y2 = run2.column("pl.y");
  for (std::size_t i = 0; i < y2.size(); ++i) {
    const double t = run2.times()[i];
    const double ref = t < 1 ? 10 + 10 * t : (t < 3 ? 20 - 10 * (t - 1) : 0.0);
    EXPECT_NEAR(y2[i], ref, 1e-9) << "t = " << t;
  }
  try {
    PiecewiseConstant::from_csv("p", bad.string());
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PiecewiseLinear::from_csv("p", (dir / "does_not_exist.csv").string()), ModelError);
}

TEST(Profiles, StartInTheMiddleOfAProfile) {
  auto m = std::make_unique<Composite>("m");
  m->add<PiecewiseConstant>("pc", std::vector<double>{0.0, 1.0, 3.0}, std::vector<double>{10.0, 20.0, 0.0});
  SolverOptions o = tight(4.0, 0.5);
  o.t0 = 2.0;
  auto run = testing::simulate(std::move(m), o, {"pc.y"});
  EXPECT_DOUBLE_EQ(run.column("pc.y").front(), 20.0);
  EXPECT_DOUBLE_EQ(run.column("pc.y").back(), 0.0);
}

}  // namespace
}  // namespace fchps::control
