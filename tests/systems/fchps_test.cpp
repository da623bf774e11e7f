// The FCHPS of the paper (issue 6): simulation 1 as one sparse DAE, with
// its physics checked (power balance, lambda_O2 regulation, SOC recharge,
// the EKF against the full model, the controllers' limits), the LQ gains
// against an independent CARE solution, the scenario files' validation and
// the second topology.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "fchps/components/battery/pack.hpp"
#include "fchps/components/battery/spm.hpp"
#include "fchps/components/control/care.hpp"
#include "fchps/components/control/lqr_block.hpp"
#include "fchps/components/hybrid/power_split.hpp"
#include "fchps/framework/recorder.hpp"
#include "support.hpp"

namespace fchps {
namespace {

using testing::run_target;

// One run of sim1 (16 s in a RelWithDebInfo build) checked against the
// paper's claims; one test, so that ctest's one-process-per-test runs it once.
TEST(Sim1, MeetsThePapersClaims) {
  const auto run = run_target("sim1");
  const testing::TargetRun* sim1 = run.get();
  {
    SCOPED_TRACE("IsTheThreeHundredTenStatePlantPlusControllerStates");
    int plant = 0, total = 0;
    for (const auto& u : sim1->assembly->unknowns()) {
      if (!u.differential) continue;
      ++total;
      for (const char* part : {"fc.", "battery.", "converter."})
        if (u.name.rfind(part, 0) == 0) ++plant;
    }
    EXPECT_EQ(plant, 310);  // 9 fuel cell + 300 P2D + 1 inductor
    EXPECT_EQ(total, 312);  // + the air PI's integral and the lambda cost integral
    EXPECT_DOUBLE_EQ(sim1->sim->time(), 500.0);
  }
  {
    SCOPED_TRACE("PowerBalancesAtTheBusAtEveryOutputAndInEnergy");
    const auto P_load = sim1->column("load.P"), P_out = sim1->column("converter.P_out"),
               P_batt = sim1->column("battery.P");
    for (std::size_t k = 0; k < P_load.size(); ++k)
      ASSERT_NEAR(P_out[k] + P_batt[k], P_load[k], 1e-6 * P_load[k]) << "output " << k;
    // Stack energy + battery energy = load energy + inductor energy (trapezoid over 0.5 s outputs).
    EXPECT_LT(sim1->figure("energy_balance_rel_error"), 1e-3);
  }
  {
    SCOPED_TRACE("OxygenRatioIsRegulatedAtTheEndOfEveryPlateau");
    for (int p = 0; p < 7; ++p)
      EXPECT_NEAR(sim1->figure("lambda_O2_plateau_end_" + std::to_string(p)), 2.0, 0.02) << "plateau " << p;
    // Transients: the 4 kW steps up dip lambda_O2 by less than 10 % (documented bound 1.8; starvation
    // begins near 1); the 15 kW step down overshoots (excess air, harmless).
    EXPECT_GT(sim1->figure("lambda_O2_min"), 1.8);
    EXPECT_LT(sim1->figure("lambda_O2_max"), 8.0);
  }
  {
    SCOPED_TRACE("BatteryIsRechargedTowardsEightyPercent");
    const auto& t = sim1->recorder->times();
    const auto soc = sim1->column("battery.soc");
    const std::size_t half = std::lower_bound(t.begin(), t.end(), 250.0) - t.begin();
    EXPECT_NEAR(soc.front(), 0.5, 1e-9);
    EXPECT_GT(soc[half], soc.front() + 0.05);
    EXPECT_GT(soc.back(), soc[half] + 0.03);  // still rising in the last 250 s
    EXPECT_LT(soc.back(), 0.8);
    for (std::size_t k = half + 1; k < soc.size(); ++k) ASSERT_GE(soc[k], soc[k - 1] - 1e-6) << "t = " << t[k];
  }
  {
    SCOPED_TRACE("EkfTracksTheFullModelWithinOnePercent");
    const auto& t = sim1->recorder->times();
    const auto soc = sim1->column("battery.soc"), est = sim1->column("ekf.soc");
    double worst = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] >= 50.0) worst = std::max(worst, std::abs(soc[k] - est[k]));
    EXPECT_LT(worst, 0.01);
    EXPECT_EQ(sim1->figure("ekf_updates"), 500.0);  // t = 0, 1, ..., 499 s (the run ends at 500 s)
  }
  {
    SCOPED_TRACE("ControllersRespectTheirLimits");
    const auto D = sim1->column("converter.D"), v_cm = sim1->column("fc.v_cm");
    for (std::size_t k = 0; k < D.size(); ++k) {
      ASSERT_GE(D[k], 0.05 - 1e-12);
      ASSERT_LE(D[k], 0.95 + 1e-12);
      ASSERT_GE(v_cm[k], 0.0 - 1e-9);
      ASSERT_LE(v_cm[k], 250.0 + 1e-9);
    }
    // The Riccati equation is re-solved on 1 % moves only: a few per load step, not per sample.
    EXPECT_GE(sim1->figure("riccati_solves"), 7.0);
    EXPECT_LT(sim1->figure("riccati_solves"), 200.0);
    EXPECT_EQ(sim1->figure("riccati_failures"), 0.0);
  }
}

// ---------------------------------------------------------------- LQ gains
// The AD sensitivity against the closed loop's finite difference, in time.
// sim1 to 60 s (the 20 -> 25 kW step at 50 s) with the loop's filter 0.1 %
// off in its plate area A (the largest sensitivity): the perturbed filter
// drives the power split, the nominal shadow reads the same measurements,
// and their difference divided by ln(1.001) must follow d soc_hat / d ln A
// of the nominal run to O(delta): the loop's own change cancels in the
// difference of two filters on the same measurements.
TEST(Sim1, SocSensitivityEqualsTheClosedLoopFiniteDifference) {
  const double delta = 1e-3;
  const auto nominal = run_target("sim1", {{"run.t_end_s", "60"}, {"addon.soc_sensitivity", "true"}});
  const auto perturbed = run_target(
      "sim1", {{"run.t_end_s", "60"}, {"addon.nominal_shadow", "true"}, {"model_error.area", exact_text(delta)}});
  const auto t = nominal->recorder->times(), tp = perturbed->recorder->times();
  const auto ad = nominal->column("ekf_sensitivity.dsoc_dln_A"), dual_soc = nominal->column("ekf_sensitivity.soc");
  const auto loop = perturbed->column("ekf.soc"), shadow = perturbed->column("ekf_nominal.soc");
  const auto loop_nominal = nominal->column("ekf.soc");
  ASSERT_EQ(t.size(), tp.size());
  double worst = 0, scale = 0, loop_moved = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    ASSERT_NEAR(t[k], tp[k], 1e-9);
    const double fd = (loop[k] - shadow[k]) / std::log1p(delta);
    worst = std::max(worst, std::abs(fd - ad[k]));
    scale = std::max(scale, std::abs(ad[k]));
    loop_moved = std::max(loop_moved, std::abs(shadow[k] - loop_nominal[k]));
    EXPECT_NEAR(dual_soc[k], loop_nominal[k], 1e-10);  // the dual filter is the nominal filter
  }
  EXPECT_GT(scale, 1e-3);  // the sensitivity is not trivially zero
  EXPECT_LT(worst, 5e-3 * scale) << "max |FD - AD| " << worst << " of max |AD| " << scale;
  std::cout << "d soc_hat / d ln A: max " << scale << ", max |closed-loop FD - AD| " << worst
            << ", nominal filter moved by the loop " << loop_moved << "\n";
}

// Tight tolerances reach the residual's round-off floor in the restarts'
// Newton: with rtol 1e-8, atol 1e-10 it alternated a step of 2e-3 of the
// tolerance for 50 iterations at the re-design near 80.8 s and the run
// failed. A stalled residual with a step below a tenth of the tolerance is
// converged; the tight run then agrees with the default one.
TEST(Sim1, TightTolerancesRunThroughTheRestarts) {
  const auto tight = run_target("sim1", {{"run.t_end_s", "85"}, {"run.rtol", "1e-8"}, {"run.atol", "1e-10"}});
  EXPECT_DOUBLE_EQ(tight->sim->time(), 85.0);
  const auto loose = run_target("sim1", {{"run.t_end_s", "85"}});
  const auto soc_t = tight->column("battery.soc"), soc_l = loose->column("battery.soc");
  ASSERT_EQ(soc_t.size(), soc_l.size());
  EXPECT_NEAR(soc_t.back(), soc_l.back(), 1e-5);
}

TEST(PowerSplit, LqGainsEqualAnIndependentCareSolution) {
  // tests/data/lq_reference.py (SciPy's solve_continuous_are on eq. 22 written out by hand).
  const double reference[2][2] = {{3.166789688406862e-03, 1.336464351791781e-01},
                                  {3.173125321352346e-03, 2.968889974185954e-01}};
  const double s[2][2] = {{20e3, 260.0}, {40e3, 240.0}};
  const auto pack = battery::paper_pack();
  hybrid::PowerSplitModel model{battery::pack_ocv_table(pack)};
  model.L_H = 1.0;
  model.Q_max_C = battery::SingleParticleModel<4>::from(pack.cell).capacity_Ah() * 3600.0;
  EXPECT_NEAR(model.Q_max_C, 36000.0, 1e-6);  // 10 Ah
  Eigen::MatrixXd Q = Eigen::Vector2d(10.0, 0.143).asDiagonal(), R = Eigen::MatrixXd::Constant(1, 1, 1e6);
  control::LQRBlock<hybrid::PowerSplitModel> block("lqr", model, Q, R, 0.0, {0.05}, {0.95});
  for (int k = 0; k < 2; ++k) {
    double x_bar[2], u_bar[1];
    model.equilibrium(s[k], x_bar, u_bar);
    EXPECT_NEAR(x_bar[0], s[k][0] / model.ocv.voltage(0.8), 1e-9);  // (20a)
    EXPECT_NEAR(u_bar[0], model.ocv.voltage(0.8) / s[k][1], 1e-12);  // (20b)
    Eigen::MatrixXd A, B;
    block.linearize(x_bar, u_bar, s[k], A, B);
    const auto care = control::solve_care(A, B, Q, R);
    EXPECT_NEAR(care.K(0, 0), reference[k][0], 1e-9 * reference[k][0]);
    EXPECT_NEAR(care.K(0, 1), reference[k][1], 1e-9 * reference[k][1]);
  }
}

// ---------------------------------------------------------------- scenario files
const SettingRow* row(const PreparedRun& p, const std::string& key) {
  for (const auto& r : p.settings)
    if (r.spec.key == key) return &r;
  ADD_FAILURE() << "no setting " << key;
  return nullptr;
}

TEST(FchpsScenarioFiles, EveryBundledFileIsValid) {
  for (const char* name : {"sim1", "sim2", "step-20-35", "step-30-35", "fc-supercap"}) {
    const auto p = testing::prepare(name);
    EXPECT_GT(p.build.options.t_end, 0.0) << name;
    EXPECT_EQ(p.target.kind, Target::Kind::Scenario) << name;
  }
  const auto sim1 = testing::prepare("sim1");
  EXPECT_EQ(sim1.target.system, "fchps");
  EXPECT_EQ(row(sim1, "load.power_W")->value, "20000,24000,28000,32000,36000,40000,25000");
  EXPECT_EQ(row(sim1, "battery.cell.soc0")->value, "0.5");
  EXPECT_NE(row(sim1, "battery.cell.soc0")->origin.find("sim1.toml:23"), std::string::npos)
      << row(sim1, "battery.cell.soc0")->origin;
  EXPECT_EQ(sim1.build.options.t_end, 500.0);
}

std::string error_of(const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / "fchps_bad.toml").string();
  std::ofstream(path) << "[scenario]\nsystem = \"fchps\"\n" << text;
  try {
    testing::prepare(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(FchpsScenarioFiles, UnknownKeysMissingUnitsAndNonsenseAreRefusedWithTheirLine) {
  const std::string load = "[load]\ntime_s = [0.0]\npower_W = [2e4]\n";
  // A key without its unit: named, with its line and the key it should be.
  auto e = error_of("[run]\nt_end = 500.0\n" + load);
  EXPECT_NE(e.find("fchps_bad.toml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("'run.t_end'"), std::string::npos) << e;
  EXPECT_NE(e.find("run.t_end_s"), std::string::npos) << e;
  // A misspelt key.
  e = error_of(load + "[ekf]\nsample_tme_s = 1.0\n");
  EXPECT_NE(e.find("fchps_bad.toml:7"), std::string::npos) << e;
  EXPECT_NE(e.find("ekf.sample_time_s"), std::string::npos) << e;
  // A key of another system is refused, not ignored.
  e = error_of(load + "[supercap]\nC_F = 99.0\n");
  EXPECT_NE(e.find("fchps_bad.toml:7"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'supercap.C_F' for system 'fchps'"), std::string::npos) << e;
  // Values without physical sense.
  e = error_of(load + "[battery.cell]\nsoc0 = 1.5\n");
  EXPECT_NE(e.find("fchps_bad.toml:7"), std::string::npos) << e;
  EXPECT_NE(e.find("battery.cell.soc0"), std::string::npos) << e;
  EXPECT_NE(e.find("outside (0, 1)"), std::string::npos) << e;
  e = error_of("[load]\ntime_s = [0.0, 5.0]\npower_W = [2e4]\n");
  EXPECT_NE(e.find("load.power_W"), std::string::npos) << e;
  e = error_of("[load]\ntime_s = [0.0, 0.0]\npower_W = [2e4, 3e4]\n");
  EXPECT_NE(e.find("increase"), std::string::npos) << e;
  const std::string path = (std::filesystem::temp_directory_path() / "fchps_bad_system.toml").string();
  std::ofstream(path) << "[scenario]\nsystem = \"fchpss\"\n" << load;
  try {
    testing::prepare(path);
    ADD_FAILURE() << "an unknown system was accepted";
  } catch (const std::exception& ex) {
    e = ex.what();
  }
  EXPECT_NE(e.find("fchps_bad_system.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean fchps"), std::string::npos) << e;
}

TEST(FchpsScenarioFiles, CommandLineOverridesAreValidatedToo) {
  try {
    testing::prepare("sim1", {{"battery.cell.soc0", "1.2"}});
    ADD_FAILURE() << "soc0 = 1.2 was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--set battery.cell.soc0: 'battery.cell.soc0' = 1.2 is outside (0, 1)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(testing::prepare("sim1", {{"ekf.soc", "0.5"}}), UsageError);
  // A key absent from the file can be set (its default is listed).
  EXPECT_NO_THROW(testing::prepare("step-30-35", {{"ekf.sample_time_s", "0.5"}}));
  // One name per value: the converter's inductance is the parameter's key, the same in files and here.
  const auto p = testing::prepare("sim1", {{"converter.L_H", "2"}});
  EXPECT_EQ(p.build.model->parameter("converter.L")(), 2.0);
}

// ---------------------------------------------------------------- the second topology
TEST(FcSupercap, UltracapacitorTopologyBalancesPowerAndRegulatesBusAndOxygen) {
  auto r = run_target("fc-supercap");
  EXPECT_DOUBLE_EQ(r->sim->time(), 120.0);
  EXPECT_LT(r->figure("bus_power_balance_max_rel_error"), 1e-6);
  for (int p = 0; p < 3; ++p)
    EXPECT_NEAR(r->figure("lambda_O2_plateau_end_" + std::to_string(p)), 2.0, 0.02) << "plateau " << p;
  // The bank buffers the steps and is brought back to its set-point; the stack carries the load.
  const auto v = r->column("bus_voltage.v"), P_st = r->column("fc.P_st"), P_bank = r->column("supercap.P");
  EXPECT_NEAR(v.back(), 105.0, 1.0);
  EXPECT_NEAR(P_st.back(), 25e3, 0.08 * 25e3);
  EXPECT_LT(std::abs(P_bank.back()), 0.05 * 25e3);
  EXPECT_GT(*std::max_element(P_bank.begin(), P_bank.end()), 2e3);  // it did take the 10 kW step
}

}  // namespace
}  // namespace fchps
