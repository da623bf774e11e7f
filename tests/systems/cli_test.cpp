// The command-line program: list, info, run and its files, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support.hpp"

namespace {

namespace fs = std::filesystem;

using Result = fchps::testing::CommandResult;
Result fchps(const std::string& args) { return fchps::testing::fchps_cli(args); }

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fchps_cli_test_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(Cli, HelpAndList) {
  auto r = fchps("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("Usage:"), std::string::npos);
  // Every verb answers --help.
  for (const char* verb : {"list", "types", "info", "run", "sweep", "sweep plan", "sweep run", "sweep merge", "sweep mpi",
                           "robustness", "tune"}) {
    const auto h = fchps(std::string(verb) + " --help");
    EXPECT_EQ(h.status, 0) << verb << ": " << h.output;
    EXPECT_NE(h.output.find("Usage:"), std::string::npos) << verb << ": " << h.output;
  }
  r = fchps("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.output.rfind("fchps " FCHPS_PROJECT_VERSION "+", 0), 0u) << r.output;  // CMake's project version
  r = fchps("list");
  EXPECT_EQ(r.status, 0);
  for (const char* name : {"rlc", "rc", "rc_pi", "robertson", "heat2d"}) EXPECT_NE(r.output.find(name), std::string::npos);
}

TEST(Cli, InfoCountsTheDae) {
  const auto r = fchps("info heat2d");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("unknowns            100"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("differential      64"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("jacobian non-zeros  356"), std::string::npos) << r.output;
}

TEST(Cli, RunWritesResultsAndSummary) {
  const fs::path dir = scratch("run");
  const auto r = fchps("run rc --set r.R_Ohm=2000 --set run.t_end_s=2 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string summary = read(dir / "summary.json");
  for (const char* key : {"\"wall_time_s\"", "\"steps\"", "\"residual_evals\"", "\"jacobian_evals\"", "\"status\": \"ok\""})
    EXPECT_NE(summary.find(key), std::string::npos) << key << "\n" << summary;
  const std::string csv = read(dir / "results.csv");
  EXPECT_EQ(csv.rfind("time [s],c.v [V],r.p.i [A]\n", 0), 0u) << csv.substr(0, 80);
  // Last row: t = 2 s with tau = R C = 2 s -> v = 10 (1 - e^-1).
  const auto last = csv.find_last_of('\n', csv.size() - 2);
  const std::string row = csv.substr(last + 1);
  EXPECT_EQ(row.rfind("2,", 0), 0u) << row;
  EXPECT_NEAR(std::stod(row.substr(2)), 10.0 * (1.0 - std::exp(-1.0)), 1e-5);
}

TEST(Cli, UnknownParameterSuggestsCloseNames) {
  const auto r = fchps("run rc --set r.Rr=3 --out " + scratch("bad").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--set r.Rr: unknown key 'r.Rr' for system 'rc'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("r.R_Ohm"), std::string::npos) << r.output;
  // A parameter without its unit, or in another one, is named with the key to write.
  auto u = fchps("run rc --set r.R=3 --out " + scratch("bad").string());
  EXPECT_EQ(u.status, 2);
  EXPECT_NE(u.output.find("the parameter R of 'r' is in Ohm: write r.R_Ohm"), std::string::npos) << u.output;
  u = fchps("run rc --set r.R_kOhm=3 --out " + scratch("bad").string());
  EXPECT_EQ(u.status, 2);
  EXPECT_NE(u.output.find("write r.R_Ohm"), std::string::npos) << u.output;
}

TEST(Cli, BadValuesAndScenariosAreRefused) {
  auto r = fchps("run rc --set c.C_F=-1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("'c.C_F'"), std::string::npos) << r.output;
  r = fchps("run rc --set c.C_F=abc");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("not a number"), std::string::npos) << r.output;
  r = fchps("run rlx");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("did you mean rlc"), std::string::npos) << r.output;
  r = fchps("frobnicate");
  EXPECT_EQ(r.status, 2);
  // Named choices: an unknown name lists the known ones; a scenario file key without its unit is named.
  r = fchps("run fc-steady --set fc.p_sat=magnus");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("known: nguyen-white, book-polynomial, ccps"), std::string::npos) << r.output;
  r = fchps("run sim1 --set battery.cell.soc0=1.5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("'battery.cell.soc0' = 1.5 is outside (0, 1)"), std::string::npos) << r.output;
  r = fchps("run sim1 --set battery.soc0=0.6");  // a key of an earlier version: the one that replaced it
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("did you mean battery.cell.soc0"), std::string::npos) << r.output;
  r = fchps("run sim1 --set ekf.sample_time=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("ekf.sample_time_s"), std::string::npos) << r.output;
}

TEST(Cli, NamedChoiceSelectsTheCorrelation) {
  const fs::path a = scratch("psat_b1"), b = scratch("psat_book");
  ASSERT_EQ(fchps("run fc-steady --out " + a.string()).status, 0);
  ASSERT_EQ(fchps("run fc-steady --set fc.p_sat=book-polynomial --out " + b.string()).status, 0);
  EXPECT_NE(read(a / "results.csv"), read(b / "results.csv"));  // the steady point moved
}

TEST(Cli, FailedRunKeepsResultsUpToTheFailure) {
  const fs::path dir = scratch("fail");
  const auto r = fchps("run rlc --set run.max_steps=50 --out " + dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("IDA_TOO_MUCH_WORK"), std::string::npos) << r.output;
  const std::string summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  const std::string csv = read(dir / "results.csv");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 2) << csv;  // header, t0 and rows before the failure
}

}  // namespace

namespace {

TEST(Cli, ScenarioSettingsShapeTheRunAndItsSummary) {
  const fs::path dir = scratch("cell");
  const auto r = fchps("run cell-discharge --set c_rate=10 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("reached the cut-off v_min = 2.8 V"), std::string::npos) << summary;
  const auto at = summary.find("\"capacity_Ah\": ");
  ASSERT_NE(at, std::string::npos) << summary;
  const double capacity = std::stod(summary.substr(at + 15));
  EXPECT_GT(capacity, 3.5);  // 10C: 60 A for ~232 s, diffusion-limited well below 6 Ah
  EXPECT_LT(capacity, 4.2);
  const auto bad = fchps("run cell-discharge --set c_rat=2");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("did you mean c_rate"), std::string::npos) << bad.output;
}

}  // namespace
