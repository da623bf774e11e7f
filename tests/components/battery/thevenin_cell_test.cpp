// The Thevenin equivalent-circuit cell against its closed-form solution under
// a constant current, and its cut-off.
#include <gtest/gtest.h>

#include <cmath>

#include "fchps/components/battery/thevenin_cell.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "support.hpp"

namespace fchps {
namespace {

const std::vector<double> kSoc{0.0, 0.5, 1.0}, kOcv{3.0, 3.6, 4.2};

std::unique_ptr<Composite> discharged_cell(double ampere, double soc0) {
  auto sys = std::make_unique<Composite>("bench");
  auto& cell = sys->add<battery::TheveninCell>("cell", kSoc, kOcv, 10.0);
  auto& load = sys->add<electrical::ConstantCurrent>("load", ampere);  // from cell.p through the load to cell.n
  auto& ground = sys->add<electrical::Ground>("ground");
  sys->connect(load.p, cell.p);
  sys->connect(load.n, cell.n);
  sys->connect(cell.n, ground.p);
  cell.soc0.set(soc0);
  cell.R0.set(4e-3);
  cell.R1.set(2e-3);
  cell.C1.set(5e3);  // tau = R1 C1 = 10 s
  cell.v_min.set(3.3);
  return sys;
}

TEST(TheveninCell, ConstantCurrentFollowsTheClosedForm) {
  const double I = 20.0, Q = 10.0, R0 = 4e-3, R1 = 2e-3, tau = 10.0, soc0 = 0.9;
  auto run = testing::simulate(discharged_cell(I, soc0), testing::tight(600.0, 5.0), {"cell.soc", "cell.v1", "cell.v",
                                                                                       "cell.i", "cell.P"});
  const auto& t = run.times();
  ASSERT_GT(t.size(), 100u);
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double soc = soc0 - I * t[k] / (3600.0 * Q);
    const double v1 = I * R1 * (1.0 - std::exp(-t[k] / tau));
    const double ocv = soc < 0.5 ? 3.0 + 1.2 * soc : 3.6 + 1.2 * (soc - 0.5);
    EXPECT_NEAR(run.column("cell.soc")[k], soc, 1e-9) << "t = " << t[k];
    EXPECT_NEAR(run.column("cell.v1")[k], v1, 1e-8) << "t = " << t[k];
    EXPECT_NEAR(run.column("cell.v")[k], ocv - R0 * I - v1, 1e-8) << "t = " << t[k];
    EXPECT_NEAR(run.column("cell.P")[k], run.column("cell.v")[k] * I, 1e-9);
  }
}

TEST(TheveninCell, DischargeStopsAtTheCutOff) {
  // 3.3 V is reached where OCV - R0 I - I R1 (settled) = 3.3: 3.0 + 1.2 soc - 0.12 = 3.3, soc = 0.35.
  auto run = testing::simulate(discharged_cell(20.0, 0.9), testing::tight(3600.0, 10.0), {"cell.soc", "cell.v"});
  EXPECT_FALSE(run.simulation->stop_reason().empty());
  EXPECT_NE(run.simulation->stop_reason().find("cut-off v_min = 3.3 V"), std::string::npos) << run.simulation->stop_reason();
  EXPECT_NEAR(run.column("cell.soc").back(), 0.35, 1e-3);
  EXPECT_NEAR(run.simulation->time(), (0.9 - 0.35) * 3600.0 * 10.0 / 20.0, 5.0);
}

TEST(TheveninCell, RefusesABadTable) {
  EXPECT_THROW(battery::TheveninCell("c", {0.0}, {3.0}), ModelError);
  EXPECT_THROW(battery::TheveninCell("c", {0.0, 0.0}, {3.0, 4.0}), ModelError);
  EXPECT_THROW(battery::TheveninCell("c", {0.0, 1.0}, {3.0}), ModelError);
}

}  // namespace
}  // namespace fchps
