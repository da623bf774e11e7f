// The cycler channel on the P2D cell: a 1C constant-current charge that
// turns into a constant-voltage hold at 3.95 V (the Smith cell is full at
// an OCV of 3.89 V) and ends at C/20, and a 2C
// discharge that rests at its cut-off (the cell relaxes back up).
#include <gtest/gtest.h>

#include <cmath>

#include "fchps/components/battery/p2d_cell.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/cycler.hpp"
#include "support.hpp"

namespace fchps {
namespace {

testing::Run cycle(double current, double v_limit, electrical::CyclerAfterLimit after, double i_end, double soc0,
                   double t_end) {
  auto m = std::make_unique<Composite>("m");
  auto& cell = m->add<battery::P2DCell>("cell", battery::smith_cell(), battery::P2DMesh{}, soc0);
  auto& cycler = m->add<electrical::Cycler>("cycler", current, v_limit, after, i_end);
  auto& ground = m->add<electrical::Ground>("ground");
  m->connect(cycler.p, cell.p);
  m->connect(cycler.n, cell.n);
  m->connect(cell.n, ground.p);
  SolverOptions o;
  o.t_end = t_end;
  o.output_interval = 10.0;
  o.rtol = 1e-7;
  o.atol = 1e-9;
  return testing::simulate(std::move(m), o, {"cycler.v", "cycler.i", "cell.soc"});
}

TEST(Cycler, ConstantCurrentThenConstantVoltageChargeEndsAtTheTaperCurrent) {
  auto run = cycle(-6.0, 3.95, electrical::CyclerAfterLimit::ConstantVoltage, 0.3, 0.2, 20000.0);
  const auto& stop = run.simulation->stop_reason();
  EXPECT_NE(stop.find("constant-voltage step ended"), std::string::npos) << stop;
  const auto v = run.column("cycler.v"), i = run.column("cycler.i"), soc = run.column("cell.soc");
  std::size_t cv = 0;  // first output in the CV step
  while (cv < v.size() && std::abs(i[cv] + 6.0) < 1e-9) ++cv;
  ASSERT_GT(cv, 10u);
  ASSERT_LT(cv + 5, v.size());
  for (std::size_t k = 0; k < cv; ++k) EXPECT_LT(v[k], 3.95 + 1e-9);
  for (std::size_t k = cv; k < v.size(); ++k) {
    EXPECT_NEAR(v[k], 3.95, 1e-9) << "output " << k;  // held
    EXPECT_GT(i[k], -6.0);                              // tapering charge current
    if (k > cv) {
      EXPECT_GE(i[k], i[k - 1] - 1e-12);  // monotonic towards 0
    }
  }
  EXPECT_NEAR(i.back(), -0.3, 1e-6);  // the root ends the step exactly at C/20
  EXPECT_GT(soc.back(), soc[cv]);     // the CV step adds charge
  std::printf("CCCV: CV from SOC %.4f, ends at %.4f\n", soc[cv], soc.back());
  EXPECT_LT(soc.back(), 1.1);
}

TEST(Cycler, DischargeRestsAtTheCutOffAndTheVoltageRelaxes) {
  auto run = cycle(12.0, 3.3, electrical::CyclerAfterLimit::Rest, 0.0, 0.9, 3000.0);
  EXPECT_TRUE(run.simulation->stop_reason().empty());
  EXPECT_DOUBLE_EQ(run.simulation->time(), 3000.0);
  const auto v = run.column("cycler.v"), i = run.column("cycler.i"), soc = run.column("cell.soc");
  std::size_t rest = 0;
  while (rest < i.size() && i[rest] > 1e-9) ++rest;
  ASSERT_GT(rest, 5u);
  ASSERT_LT(rest + 10, i.size());
  for (std::size_t k = rest; k < i.size(); ++k) {
    EXPECT_NEAR(i[k], 0.0, 1e-12);
    EXPECT_NEAR(soc[k], soc[rest], 1e-9);  // no current, no change of the bulk SOC
  }
  EXPECT_GT(v.back(), 3.3 + 0.05);        // relaxed above the cut-off
  EXPECT_GE(v.back(), v[rest + 1] - 1e-9);
}

}  // namespace
}  // namespace fchps
