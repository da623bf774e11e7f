// Reliability: no silent data loss, no crash on any input file, every
// unphysical value refused by name. Each test reproduces a defect found by a
// mutation campaign or by injected faults (docs/reliability.md).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "fchps/framework/assembly.hpp"
#include "fchps/systems/library.hpp"
#include "support.hpp"

namespace {

namespace fs = std::filesystem;

using Result = fchps::testing::CommandResult;
Result fchps(const std::string& args) { return fchps::testing::fchps_cli(args); }

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fchps_reliability_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(read(dir / "summary.json")); }

// Starts `fchps args...` as a child process (stdout and stderr to /dev/null).
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(FCHPS_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execv(FCHPS_CLI, argv.data());
    _exit(127);
  }
  return pid;
}

// sim2 stretched to 2000 s (about 4 s of solving in Release): long enough to
// be killed or interrupted mid-way whatever its tolerance and the machine.
std::vector<std::string> long_run(const fs::path& out) {
  return {"run", "sim2", "--set", "run.t_end_s=2000", "--out", out.string()};
}

// Waits until `file` exists (or a few seconds have passed).
void wait_for(const fs::path& file) {
  for (int k = 0; k < 400 && !fs::exists(file); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

TEST(Reliability, AFullDiskIsAFailureWithThePathAndTheReasonNotASilentOk) {
  const fs::path dir = scratch("full");
  fs::create_symlink("/dev/full", dir / "results.csv");
  const auto r = fchps("run rc --out " + dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("cannot write '" + (dir / "results.csv").string() + "': No space left on device"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(summary(dir)["status"], "failed");
  // A summary that cannot be written is an error too (and the device is not replaced by the rename).
  const fs::path dir2 = scratch("full_summary");
  fs::create_symlink("/dev/full", dir2 / "summary.json");
  const auto r2 = fchps("run rc --out " + dir2.string());
  EXPECT_EQ(r2.status, 1) << r2.output;
  EXPECT_NE(r2.output.find("is not a regular file"), std::string::npos) << r2.output;
  EXPECT_TRUE(fs::is_symlink(dir2 / "summary.json"));
}

TEST(Reliability, AKilledRunLeavesASummaryThatSaysItDidNotFinish) {
  const fs::path dir = scratch("killed");
  ASSERT_EQ(fchps("run sim1 --set run.t_end_s=5 --out " + dir.string()).status, 0);
  EXPECT_EQ(summary(dir)["status"], "ok");
  const pid_t pid = spawn(long_run(dir));
  // Killed while it runs: after its summary says "running" and its first rows are out.
  for (int k = 0; k < 400 && read(dir / "summary.json").find("\"running\"") == std::string::npos; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const auto s = summary(dir);
  EXPECT_EQ(s["scenario"], "sim2");
  EXPECT_EQ(s["status"], "running");  // not the earlier sim1's "ok"
}

TEST(Reliability, AnInterruptFinishesTheRowAndWritesAnInterruptedSummary) {
  const fs::path dir = scratch("interrupted");
  const pid_t pid = spawn(long_run(dir));
  for (int k = 0; k < 400 && read(dir / "summary.json").find("\"running\"") == std::string::npos; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_GT(s["t_reached"].get<double>(), 0.0);
  EXPECT_LT(s["t_reached"].get<double>(), 2000.0);
  // Every row of results.csv is whole: as many cells as the header.
  std::istringstream csv(read(dir / "results.csv"));
  std::string line;
  std::getline(csv, line);
  const auto cells = std::count(line.begin(), line.end(), ',');
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), cells) << "row " << rows;
  }
  EXPECT_GT(rows, 1);
}

TEST(Reliability, ARefusedRunLeavesTheFolderAsItWasAndTwoRunsCannotShareOne) {
  const fs::path dir = scratch("refused");
  ASSERT_EQ(fchps("run rc --out " + dir.string()).status, 0);
  const std::string csv = read(dir / "results.csv"), before = read(dir / "summary.json");
  auto r = fchps("run rc --set run.atol=-1 --out " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("'run.atol' = -1 is outside [0, 1e+06]"), std::string::npos) << r.output;
  EXPECT_EQ(read(dir / "results.csv"), csv);
  EXPECT_EQ(read(dir / "summary.json"), before);
  // A second run into a folder another run is writing is refused, not interleaved.
  const fs::path busy = scratch("busy");
  const pid_t pid = spawn(long_run(busy));
  wait_for(busy / "results.csv");
  r = fchps("run rc --out " + busy.string());
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("another fchps run is writing into"), std::string::npos) << r.output;
}

TEST(Reliability, AFileThatWouldOverflowTheParserIsRefusedWithItsLine) {
  const fs::path dir = scratch("deep");
  std::string header = "[a";
  for (int k = 0; k < 50000; ++k) header += ".a";
  std::ofstream(dir / "dotted.toml") << "[model]\n" << header << "]\nx = 1\n";
  auto r = fchps("info " + (dir / "dotted.toml").string());
  EXPECT_EQ(r.status, 2) << r.output.substr(0, 300);
  EXPECT_NE(r.output.find("dotted.toml:2: a key or table header with more than 64 dotted parts"), std::string::npos)
      << r.output.substr(0, 300);
  std::ofstream(dir / "nested.toml") << "[model]\nx = " << std::string(20000, '[') << std::string(20000, ']') << "\n";
  r = fchps("info " + (dir / "nested.toml").string());
  EXPECT_EQ(r.status, 2) << r.output.substr(0, 300);
  EXPECT_NE(r.output.find("nested.toml:2: arrays or inline tables nested more than 64 deep"), std::string::npos)
      << r.output.substr(0, 300);
  // The same for a sweep manifest.
  std::ofstream(dir / "deep.json") << "{\"study\": \"grid\", \"items\": " << std::string(100000, '[')
                                   << std::string(100000, ']') << "}";
  r = fchps("sweep run " + (dir / "deep.json").string());
  EXPECT_EQ(r.status, 2) << r.output.substr(0, 300);
  EXPECT_NE(r.output.find("nested deeper than 64 levels"), std::string::npos) << r.output.substr(0, 300);
  // A 100 kB key is named (shortened) at once, without a search for near names.
  r = fchps("info rc --set " + std::string(100000, 'k') + "=1");  // (an argument may hold 128 KiB)
  EXPECT_EQ(r.status, 2);
  EXPECT_LT(r.output.size(), 2000u);
}

TEST(Reliability, UnboundedOutputAndUnphysicalValuesAreRefusedByName) {
  auto r = fchps("run rc --set run.output_interval_s=1e-12 --out " + scratch("rows").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the run would write 5000000000001 rows"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--set run.max_rows=N"), std::string::npos) << r.output;
  const std::pair<const char*, const char*> refused[] = {
      {"run.rtol=inf", "'run.rtol' = inf is outside [0, 1]"},
      {"run.t_end_s=inf", "'run.t_end_s' = inf s is outside"},
      {"run.t0_s=-inf", "'run.t0_s' = -inf s is outside"},
      {"ekf.sample_time_s=1e-300", "'ekf.sample_time_s' = 1e-300 s is outside [0.001, 3600] s"},
      {"noise.voltage_V=1e30", "'noise.voltage_V' = 1e+30 V is outside [0, 100] V"},
      {"noise.flow_kg_s=1e308", "'noise.flow_kg_s' = 1e+308 kg/s is outside [0, 1] kg/s"},
      {"noise.sample_time_s=1e-9", "'noise.sample_time_s' = 1e-09 s is outside"},
      {"converter.L_H=4294967296", "'converter.L_H' = 4294967296 H is outside (0, 1000] H"},
      {"power_ctrl.soc_ref=nan", "'power_ctrl.soc_ref' = nan is outside (0, 1)"},
      {"battery.n_r=2.5", "'battery.n_r' = 2.5 is not a whole number"},
      {"battery.n_r=nan", "'battery.n_r' = nan is not a whole number"},
      {"noise.seed=1e300", "'noise.seed' = 1e+300 is outside"},
      {"run.max_steps=1e300", "'run.max_steps' = 1e+300 is outside"},
      {"run.step_hold_min=1.5", "'run.step_hold_min' = 1.5 is outside [0, 1]"},
      {"run.step_growth_max=1.5", "'run.step_growth_max' = 1.5 is below step_hold_max = 2"},
      {"ekf.sample_time_s=1e-308", "'ekf.sample_time_s' = 1e-308 s is outside"},
      // A standard deviation whose square underflows to 0 (found by tests/fuzz).
      {"ekf.sigma_v_V=1e-308", "'ekf.sigma_v_V' = 1e-308 V is outside [1e-09, 10] V"},
      {"ekf.sigma_soc0=1e-200", "'ekf.sigma_soc0' = 1e-200 is outside [1e-09, 1]"},
  };
  for (const auto& [set, message] : refused) {
    r = fchps("info sim1 --set " + std::string(set));
    EXPECT_EQ(r.status, 2) << set << ": " << r.output;
    EXPECT_NE(r.output.find("--set " + std::string(set).substr(0, std::string(set).find('=')) + ": " + message),
              std::string::npos)
        << set << ": " << r.output;
  }
}

TEST(Reliability, AStateOutsideItsPhysicalRangeIsAFailureNamingIt) {
  // 1000 A is far past what the B1 air supply can feed: the steady start has
  // a negative oxygen mass in the cathode. That was written as "ok".
  const fs::path dir = scratch("range");
  const auto r = fchps("run fc-steady --set load.I_A=1000 --out " + dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "failed");
  const std::string message = s["message"];
  EXPECT_NE(message.find("'fc.ca.m_O2' = -0.00482"), std::string::npos) << message;
  EXPECT_NE(message.find("kg left its physical range [0, inf]"), std::string::npos) << message;
  EXPECT_NE(message.find("after the initialisation"), std::string::npos) << message;
  // The B1 point itself is inside every range.
  EXPECT_EQ(fchps("run fc-steady --out " + scratch("range_ok").string()).status, 0);
}

// The declared ranges of the states a domain expert bounds (checked at
// outputs; equations unchanged).
TEST(Reliability, StatesWithAPhysicalBoundDeclareIt) {
  const double inf = std::numeric_limits<double>::infinity();
  auto expect_range = [](const fchps::Assembly& a, const std::string& name, double lo, double hi) {
    const int k = a.find(name);
    ASSERT_GE(k, 0) << name;
    EXPECT_EQ(a.unknowns()[k].min, lo) << name;
    EXPECT_EQ(a.unknowns()[k].max, hi) << name;
  };
  const fchps::GivenValues none;
  const auto fc = fchps::system_library().at("fc-steady").build(none);
  const fchps::Assembly a(*fc.model);
  for (const char* mass : {"fc.ca.m_O2", "fc.ca.m_N2", "fc.ca.m_w", "fc.an.m_H2", "fc.an.m_w", "fc.sm.m"})
    expect_range(a, mass, 0.0, inf);
  for (const char* pressure : {"fc.sm.p", "fc.rm.p"}) expect_range(a, pressure, 0.0, inf);
  expect_range(a, "fc.v_st", 0.0, inf);
  expect_range(a, "fc.shaft.w", -inf, inf);  // none where none is obvious
  const auto cell = fchps::system_library().at("cell-discharge").build(none);
  const fchps::Assembly b(*cell.model);
  for (const char* c : {"cell.c_s_n[0]", "cell.c_s_n[131]", "cell.c_s_p[5]"}) expect_range(b, c, 0.0, inf);
  for (const char* theta : {"cell.theta_n[0]", "cell.theta_p[11]"}) expect_range(b, theta, 0.0, 1.0);
}

TEST(Reliability, ADischargeThatWouldStartPastItsCutOffIsRefusedBeforeItRuns) {
  // A cut-off above the start voltage never fires (a root is a change of
  // sign): the discharge went on to -78 V and failed an hour later.
  const fs::path dir = scratch("cut_off");
  auto r = fchps("run cell-discharge --set cell.v_min_V=5 --out " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--set cell.v_min_V: 'cell.v_min_V' = 5 V is not below the start voltage of 'cell', 3.89"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("(the open-circuit voltage at cell.soc0 = 1)"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "results.csv"));
  // The charge cut-off below the start, and the same in the FCHPS's pack.
  r = fchps("info cell-discharge --set cell.v_max_V=3");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--set cell.v_max_V: 'cell.v_max_V' = 3 V is not above the start voltage"), std::string::npos)
      << r.output;
  r = fchps("info sim1 --set battery.cell.v_min_V=4.2");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("'battery.cell.v_min_V' = 4.2 V is not below the start voltage of 'battery.cell'"),
            std::string::npos)
      << r.output;
  // A cut-off below the start is a normal discharge.
  EXPECT_EQ(fchps("info cell-discharge --set cell.v_min_V=3.5").status, 0);
}

TEST(Reliability, AFailedControllerDesignNamesTheBlockAndTheSettingsItRead) {
  // 1e-300 H puts 1e302 into the controller model's B: LAPACK answered
  // "CARE: internal error: dgees argument 6 invalid", naming nothing.
  const auto r = fchps("info sim1 --set converter.L_H=1e-300");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("LQR 'power_ctrl': no first gain at the design point s = (20000, 250): CARE: B R^-1 B^T "
                          "overflows"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("gives A = ["), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("; the design reads load.power_W[0] = 20000 W ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sim1.toml:20), battery.cell.soc0 = 0.5 ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("converter.L_H = 1e-300 H (--set converter.L_H)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("power_ctrl.r_D = 1e+06"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("dgees"), std::string::npos) << r.output;
}

TEST(Reliability, AParameterOutsideItsBoundsIsRefusedWithKeyValueBoundsAndOrigin) {
  auto r = fchps("info rc --set r.R_Ohm=nan");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--set r.R_Ohm: parameter 'r.R_Ohm' (electrical.Resistor: resistance) = nan Ohm is outside "
                          "(0, inf) Ohm: it is not a finite number"),
            std::string::npos)
      << r.output;
  // A parameter with no declared bounds still takes finite values only.
  r = fchps("info fc-steady --set load.I_A=-inf");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--set load.I_A: parameter 'load.I_A' (electrical.ConstantCurrent: source current) = -inf A "
                          "is outside (-inf, inf) A: it is not a finite number"),
            std::string::npos)
      << r.output;
  r = fchps("info rc --set c.C_F=1e400");  // reads as inf
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("parameter 'c.C_F'"), std::string::npos) << r.output;
  // In a model file: the file and line of the value.
  const fs::path dir = scratch("parameter");
  std::ofstream(dir / "bad.toml") << "[model]\nconnect = [[\"s.p\", \"c.p\"], [\"c.n\", \"s.n\"], [\"s.n\", \"g.p\"]]\n"
                                     "[s]\ntype = \"electrical.ConstantVoltage\"\nV_V = 1.0\n"
                                     "[c]\ntype = \"electrical.Capacitor\"\nC_F = -1e-3\n"
                                     "[g]\ntype = \"electrical.Ground\"\n";
  r = fchps("info " + (dir / "bad.toml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("bad.toml:8: parameter 'c.C_F' (electrical.Capacitor: capacitance) = -0.001 F is outside "
                          "(0, inf) F: it must be > 0"),
            std::string::npos)
      << r.output;
  std::ofstream(dir / "nan.toml") << "[model]\nconnect = [[\"s.p\", \"c.p\"], [\"c.n\", \"s.n\"], [\"s.n\", \"g.p\"]]\n"
                                     "[s]\ntype = \"electrical.ConstantVoltage\"\nV_V = nan\n"
                                     "[c]\ntype = \"electrical.Capacitor\"\nC_F = 1e-3\n"
                                     "[g]\ntype = \"electrical.Ground\"\n";
  r = fchps("info " + (dir / "nan.toml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("nan.toml:5: parameter 's.V_V'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("it is not a finite number"), std::string::npos) << r.output;
}

// Refusals the mutation campaign (tests/fuzz) found naming no file:line.
TEST(Reliability, EveryRefusalOfAMutatedFileNamesItsLine) {
  const fs::path dir = scratch("fuzz_findings");
  // A file that is neither a model nor a scenario (a [model] line deleted).
  std::ofstream(dir / "neither.toml") << "# a comment\n[scenario]\ndescription = \"d\"\n";
  auto r = fchps("info " + (dir / "neither.toml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("neither.toml:2: names no system ([scenario] system = \"...\") and is no model file"),
            std::string::npos)
      << r.output;
  // A check across two settings where the one it names kept its default:
  // the other one's line (time_s moved out of [load] by a line swap).
  std::ofstream(dir / "three.toml") << "[scenario]\nsystem = \"fchps\"\n[load]\ntime_s = [0, 10, 20]\n";
  r = fchps("info " + (dir / "three.toml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("three.toml:4: 'load.power_W' (its default) needs one power per entry of time_s "
                          "('load.time_s' is given here)"),
            std::string::npos)
      << r.output;
  // A model file's record and roles naming nothing: at their lines.
  const std::string circuit = "[s]\ntype = \"electrical.ConstantVoltage\"\nV_V = 1.0\n[r]\ntype = \"electrical.Resistor\"\n"
                              "R_Ohm = 1.0\n[g]\ntype = \"electrical.Ground\"\n";
  std::ofstream(dir / "record.toml") << "[model]\nconnect = [[\"s.p\", \"r.p\"], [\"r.n\", \"s.n\"], [\"s.n\", \"g.p\"]]\n"
                                        "record = [\"r.nothing\"]\n"
                                     << circuit;
  r = fchps("info " + (dir / "record.toml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("record.toml:3: record: no variable or observable matches 'r.nothing'"), std::string::npos)
      << r.output;
  std::ofstream(dir / "roles.toml") << "[model]\nconnect = [[\"s.p\", \"r.p\"], [\"r.n\", \"s.n\"], [\"s.n\", \"g.p\"]]\n"
                                    << circuit << "[roles]\nsoc = \"r.v\"\nnot_a_role = \"r.v\"\n";
  r = fchps("info " + (dir / "roles.toml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("roles.toml:13: [roles]: unknown role 'not_a_role'"), std::string::npos) << r.output;
  // A bus voltage set-point that divides the first load into an infinite current.
  r = fchps("info fc-supercap --set supercap.v_ref_V=1e-308");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--set supercap.v_ref_V: 'supercap.v_ref_V' = 1e-308 V is outside [1, 10000] V"),
            std::string::npos)
      << r.output;
  // A first load the fuel cell cannot carry: its warm start fails, named by the setting.
  r = fchps("info sim1 --set load.time_s=0 --set load.power_W=1e6");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--set load.power_W: 'load.power_W': the fuel cell has no steady state at the first load, "
                          "1e+06 W (stack current 4000 A)"),
            std::string::npos)
      << r.output;
}

TEST(Reliability, TheSummaryHasItsFiguresWhateverIsRecorded) {
  const fs::path dir = scratch("record");
  const auto r = fchps("run sim1 --set run.t_end_s=10 --record fc.v_st --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["message"], "");
  for (const char* figure : {"lambda_O2_min", "soc_final", "ekf_soc_final", "riccati_solves"})
    EXPECT_TRUE(s.contains(figure)) << figure;
  EXPECT_NE(read(dir / "results.csv").rfind("time [s],fc.v_st [V],", 0), std::string::npos);
}

TEST(Reliability, AProtectiveStopIsNotOk) {
  // The battery's cut-off reached in the FCHPS: an 80 kW step drains the pack.
  const fs::path dir = scratch("stop");
  const auto r = fchps("run sim1 --set load.time_s=0,20 --set load.power_W=20e3,80e3 --set run.t_end_s=200 --out " +
                       dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "stopped") << s.dump();
  EXPECT_FALSE(s["stop_reason"].get<std::string>().empty());
  // A discharge bench ends at its cut-off by design: that is its "ok".
  const auto d = fchps("run cell-discharge --set c_rate=10 --out " + scratch("discharge").string());
  EXPECT_EQ(d.status, 0) << d.output;
}

TEST(Reliability, ReplacingOnlyRegularFiles) {
  const auto r = fchps("sweep plan grid --scenario rc --vary r.R_Ohm=1,2 -o /dev/full");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("'/dev/full': it exists and is not a regular file"), std::string::npos) << r.output;
  struct stat st {};
  ASSERT_EQ(lstat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

}  // namespace
