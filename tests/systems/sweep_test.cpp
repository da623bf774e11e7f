// The sweep runner: plans, shards, restarts, merges, MPI, and the
// robustness study (Table 2) built on them. Small scenarios (a coarse P2D
// cell discharge) keep it fast; what is asserted is the runner's contract:
// every planned scenario is run exactly once, results do not depend on how
// the work was split, and nothing finished is lost or redone.
#include <gtest/gtest.h>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "fchps/app/studies.hpp"
#include "fchps/app/sweep.hpp"
#include "support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace fchps;

using Result = fchps::testing::CommandResult;
Result sh(const std::string& cmd) { return fchps::testing::shell(cmd); }
Result fchps(const std::string& args) { return fchps::testing::fchps_cli(args); }

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fchps_sweep_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Coarse-mesh 1C..4C discharges: about 20 ms each, each with its capacity figure.
const std::string kCellGrid =
    "sweep plan grid --scenario cell-discharge --set cell.n_neg=5 --set cell.n_sep=3 --set cell.n_pos=5 "
    "--set cell.n_r=5 --vary c_rate=1,1.5,2,3 --vary cell.v_min_V=2.8,3.0";

std::set<std::string> row_ids(const fs::path& manifest) {
  std::set<std::string> ids;
  if (!fs::exists(rows_dir(manifest.string()))) return ids;
  for (const auto& e : fs::directory_iterator(rows_dir(manifest.string())))
    if (e.path().extension() == ".json") ids.insert(e.path().stem().string());
  return ids;
}

TEST(Sweep, ShardsPartitionThePlan) {
  for (std::size_t count : {0u, 1u, 7u, 29u})
    for (int n : {1, 2, 3, 8, 40}) {
      std::vector<int> seen(count, 0);
      for (int i = 0; i < n; ++i)
        for (std::size_t k : shard_items(count, i, n)) ++seen.at(k);
      for (std::size_t k = 0; k < count; ++k) EXPECT_EQ(seen[k], 1) << "item " << k << " of " << count << ", n = " << n;
    }
  EXPECT_EQ(parse_shard("2/5"), std::make_pair(2, 5));
  for (const char* bad : {"5/5", "-1/3", "1", "1/0", "a/b", "1/2x"}) EXPECT_THROW(parse_shard(bad), UsageError) << bad;
}

TEST(Sweep, ShardedRunsEqualThePlanAndRunEachScenarioOnce) {
  const fs::path dir = scratch("shards"), m = dir / "cells.json";
  auto r = fchps(kCellGrid + " -o " + m.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Manifest plan = read_manifest(m.string());
  ASSERT_EQ(plan.items.size(), 8u);
  int ran = 0;
  for (int i = 0; i < 3; ++i) {
    r = fchps("sweep run " + m.string() + " --shard " + std::to_string(i) + "/3");
    ASSERT_EQ(r.status, 0) << r.output;
    const auto at = r.output.find("ran ");
    ASSERT_NE(at, std::string::npos) << r.output;
    ran += std::stoi(r.output.substr(at + 4));
  }
  EXPECT_EQ(ran, 8);  // no scenario twice, none left out
  std::set<std::string> planned;
  for (const auto& it : plan.items) planned.insert(it.id);
  EXPECT_EQ(row_ids(m), planned);
  // A second pass over any shard finds nothing to do.
  r = fchps("sweep run " + m.string() + " --shard 1/3");
  EXPECT_NE(r.output.find("ran 0, skipped 3"), std::string::npos) << r.output;
  r = fchps("sweep merge " + m.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const MergeReport merged = merge_sweep(m.string(), plan);
  ASSERT_EQ(merged.missing, 0);
  // Rows carry what the issue asks for, and physics that can be checked:
  // the capacity falls with the rate and with a higher cut-off.
  std::map<std::pair<double, double>, double> capacity_by;
  for (const json& row : merged.rows) {
    for (const char* key : {"id", "scenario", "seed", "version", "status", "sets", "stats", "figures"})
      EXPECT_TRUE(row.contains(key)) << key;
    EXPECT_EQ(row["status"], "ok");
    const double rate = std::stod(row["sets"]["c_rate"].get<std::string>());
    const double cut = std::stod(row["sets"]["cell.v_min_V"].get<std::string>());
    capacity_by[{rate, cut}] = row["figures"]["capacity_Ah"].get<double>();
  }
  auto capacity = [&](double rate, double cut) { return capacity_by.at({rate, cut}); };
  for (double cut : {2.8, 3.0}) {
    EXPECT_GT(capacity(1, cut), capacity(1.5, cut));
    EXPECT_GT(capacity(1.5, cut), capacity(2, cut));
    EXPECT_GT(capacity(2, cut), capacity(3, cut));
  }
  for (double rate : {1.0, 1.5, 2.0, 3.0}) EXPECT_GT(capacity(rate, 2.8), capacity(rate, 3.0));
  // The merged table has a line per planned scenario.
  std::ifstream csv(merged_csv_path(m.string()));
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 9);
}

TEST(Sweep, AKilledSweepRestartsWithTheRestOnly) {
  const fs::path dir = scratch("kill"), m = dir / "cells.json";
  ASSERT_EQ(fchps(kCellGrid + " -o " + m.string()).status, 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string manifest = m.string();
    execl(FCHPS_CLI, FCHPS_CLI, "sweep", "run", manifest.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it (SIGKILL: no clean-up) once the first rows exist.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (row_ids(m).size() < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  const std::set<std::string> before = row_ids(m);
  ASSERT_GE(before.size(), 2u);
  ASSERT_LT(before.size(), 8u) << "the sweep finished before it was killed: nothing was tested";
  std::map<std::string, std::string> finished;  // finished rows must stay as they were
  for (const auto& id : before) {
    std::ifstream in(row_path(m.string(), id));
    finished[id] = std::string(std::istreambuf_iterator<char>(in), {});
  }
  const auto r = fchps("sweep run " + m.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ran " + std::to_string(8 - before.size()) + ", skipped " + std::to_string(before.size())),
            std::string::npos)
      << r.output;
  EXPECT_EQ(row_ids(m).size(), 8u);
  for (const auto& [id, text] : finished) {
    std::ifstream in(row_path(m.string(), id));
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), text) << id << " was run again";
  }
  EXPECT_EQ(fchps("sweep merge " + m.string()).status, 0);
}

TEST(Sweep, MpiRunEqualsTheSerialRun) {
  const fs::path dir = scratch("mpi"), serial = dir / "serial.json", parallel = dir / "mpi.json";
  ASSERT_EQ(fchps(kCellGrid + " -o " + serial.string()).status, 0);
  fs::copy_file(serial, parallel);
  ASSERT_EQ(fchps("sweep run " + serial.string()).status, 0);
  // Root in containers: OpenMPI refuses without these; 2 cores: oversubscribe.
  const std::string mpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + std::string(FCHPS_MPIEXEC) +
                             " --oversubscribe -np ";
  auto r = sh(mpirun + "2 " + FCHPS_CLI + " sweep mpi " + parallel.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("8 of 8 scenarios to run on 1 worker"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(rank 1)"), std::string::npos) << r.output;
  const Manifest plan = read_manifest(serial.string());
  const auto a = merge_sweep(serial.string(), plan), b = merge_sweep(parallel.string(), plan);
  ASSERT_EQ(a.missing + b.missing, 0);
  for (std::size_t k = 0; k < plan.items.size(); ++k) {
    EXPECT_EQ(a.rows[k]["stats"]["steps"], b.rows[k]["stats"]["steps"]);
    for (const auto& [key, value] : a.rows[k]["figures"].items()) {
      if (!value.is_number() || key == "real_time_factor") continue;  // a timing, not a result
      const double x = value.get<double>(), y = b.rows[k]["figures"][key].get<double>();
      EXPECT_LE(std::abs(x - y), 1e-12 * std::max(1.0, std::abs(x))) << plan.items[k].id << " " << key;
    }
  }
  // Nothing left to do, more workers than items: every worker is stopped, none hangs.
  r = sh(mpirun + "3 " + FCHPS_CLI + " sweep mpi " + parallel.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("0 of 8 scenarios to run on 2 worker"), std::string::npos) << r.output;
}

TEST(Sweep, RowsOfAnotherPlanAreRunAgainNotReused) {
  const fs::path dir = scratch("stale"), m = dir / "cells.json";
  ASSERT_EQ(fchps(kCellGrid + " -o " + m.string()).status, 0);
  ASSERT_EQ(fchps("sweep run " + m.string()).status, 0);
  // The same ids, another plan: another radial mesh for every item.
  const std::string other = kCellGrid;
  const auto at = other.find("--set cell.n_r=5");
  ASSERT_NE(at, std::string::npos);
  auto r = fchps(std::string(other).replace(at, 16, "--set cell.n_r=6") + " -o " + m.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = fchps("sweep merge " + m.string());
  EXPECT_EQ(r.status, 1) << "old rows must not count for the new plan:\n" << r.output;
  EXPECT_NE(r.output.find("8 missing"), std::string::npos) << r.output;
  r = fchps("sweep run " + m.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ran 8, skipped 0"), std::string::npos) << r.output;
  EXPECT_EQ(fchps("sweep merge " + m.string()).status, 0);
}

TEST(Sweep, BadInputNamesTheProblem) {
  const fs::path dir = scratch("bad");
  // An unknown key is refused when planning, naming the scenario and the key.
  auto r = fchps("sweep plan grid --scenario cell-discharge --vary c_rat=1,2 -o " + (dir / "m.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("c_rat"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("c_rate"), std::string::npos) << "a close match: " << r.output;
  EXPECT_FALSE(fs::exists(dir / "m.json"));
  r = fchps("sweep plan nosuch -o " + (dir / "m.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("unknown study 'nosuch'"), std::string::npos) << r.output;
  // Malformed manifests: the file and the field.
  std::ofstream(dir / "broken.json") << "{\"study\": \"grid\", \"version\": \"x\", \"items\": [{\"id\": \"a\"}]}";
  r = fchps("sweep run " + (dir / "broken.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("items[0]: missing \"scenario\""), std::string::npos) << r.output;
  std::ofstream(dir / "twice.json") << R"({"study": "grid", "version": "x", "items": [
    {"id": "a", "scenario": "rc", "sets": [], "seed": 0}, {"id": "a", "scenario": "rc", "sets": [], "seed": 0}]})";
  r = fchps("sweep run " + (dir / "twice.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("'a' appears twice"), std::string::npos) << r.output;
  std::ofstream(dir / "one.json") << R"({"study": "grid", "version": "x", "items": [
    {"id": "a", "scenario": "rc", "sets": [], "seed": 0}]})";
  r = fchps("sweep run " + (dir / "one.json").string() + " --shard 2/2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--shard 2/2: need 0 <= i < n"), std::string::npos) << r.output;
  r = fchps("sweep run " + (dir / "one.json").string() + " --vary r.R=1,2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--vary"), std::string::npos) << "CLI11 names the foreign option: " << r.output;
  r = fchps("robustness --set model_error.area=0.1 --out " + (dir / "rob").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("model_error.area is the study's own knob"), std::string::npos) << r.output;
  r = fchps("robustness --scenario rc --out " + (dir / "rob").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("addon.nominal_shadow needs a system with exactly one battery.PaperSocObserver"),
            std::string::npos)
      << r.output;
  r = fchps("sweep plan grid --scenario rc --vary run.rtol=-1,1e-6 -o " + (dir / "m.json").string());
  EXPECT_EQ(r.status, 2) << "solver options are checked when planning too";
  EXPECT_NE(r.output.find("'run.rtol' = -1 is outside [0, 1]"), std::string::npos) << r.output;
  // A scenario that fails is a row with its error, not a hole; so is a bad key in a hand-edited manifest.
  std::ofstream(dir / "fails.json") << R"({"study": "grid", "version": "x", "items": [
    {"id": "good", "scenario": "rc", "sets": [], "seed": 0},
    {"id": "too_few_steps", "scenario": "rc", "sets": [["run.max_steps", "3"]], "seed": 0},
    {"id": "bad_key", "scenario": "rc", "sets": [["r.Rx", "3"]], "seed": 0}]})";
  r = fchps("sweep run " + (dir / "fails.json").string());
  EXPECT_EQ(r.status, 1) << r.output;
  const Manifest m = read_manifest((dir / "fails.json").string());
  const MergeReport merged = merge_sweep((dir / "fails.json").string(), m);
  ASSERT_EQ(merged.rows.size(), 3u);
  EXPECT_EQ(merged.rows[0]["status"], "ok");
  EXPECT_EQ(merged.rows[1]["status"], "failed");
  EXPECT_FALSE(merged.rows[1]["message"].get<std::string>().empty());
  EXPECT_EQ(merged.rows[2]["status"], "error");
  EXPECT_NE(merged.rows[2]["message"].get<std::string>().find("r.Rx"), std::string::npos);
  EXPECT_EQ(merged.failed, 2);
}

// Table 2's structure on a shortened sim1 (60 s: the 20 -> 25 kW step at 50 s).
TEST(Robustness, TableHasThePapersRowsAndANominalZero) {
  const fs::path dir = scratch("robustness");
  const auto r = fchps("robustness --set run.t_end_s=60 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream csv(dir / "robustness-table.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("parameter,variation,e_pct2,paper_e_pct2", 0), 0u) << line;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  ASSERT_EQ(rows.size(), 26u);  // 25 rows of Table 2 and the nominal-vs-nominal check
  for (std::size_t k = 0; k < 25; ++k) {
    const double e = std::stod(rows[k][2]), paper = std::stod(rows[k][3]);
    EXPECT_TRUE(std::isfinite(e) && e >= 0) << rows[k][0] << " " << rows[k][1];
    EXPECT_TRUE(std::isfinite(paper)) << rows[k][0] << " " << rows[k][1];
    EXPECT_EQ(rows[k].back(), "ok");
  }
  // The paper's values are beside ours, in the paper's order.
  EXPECT_EQ(rows[0][0] + " " + rows[0][1], "c_smax_p -20%");
  EXPECT_DOUBLE_EQ(std::stod(rows[0][3]), 1.1e-1);
  EXPECT_EQ(rows[8][0] + " " + rows[8][1], "D_s_n -20%");
  EXPECT_DOUBLE_EQ(std::stod(rows[8][3]), 6.11e-3);
  EXPECT_DOUBLE_EQ(std::stod(rows[24][3]), 8.89e-1);
  EXPECT_GT(std::stod(rows[3][2]), std::stod(rows[2][2])) << "+20 % moves the estimate more than +10 %";
  EXPECT_EQ(rows[24][0], "c_smax_p+c_smax_n");
  EXPECT_EQ(rows[25][0], "nominal");
  EXPECT_EQ(std::stod(rows[25][2]), 0.0);  // the same filter twice: exactly zero
  // First order from the AD sensitivities (column 7): e = eps^2 S + O(eps^3) with eps = ln(1 + delta).
  // Each +-10 % row within 25 %; their mean, where the odd eps^3 term nearly cancels, within 10 %.
  for (std::size_t p = 0; p < 6; ++p) {
    const double minus = std::stod(rows[4 * p + 1][2]), plus = std::stod(rows[4 * p + 2][2]);
    const double first_minus = std::stod(rows[4 * p + 1][7]), first_plus = std::stod(rows[4 * p + 2][7]);
    EXPECT_NEAR(minus, first_minus, 0.25 * first_minus) << rows[4 * p][0] << " -10%";
    EXPECT_NEAR(plus, first_plus, 0.25 * first_plus) << rows[4 * p][0] << " +10%";
    EXPECT_NEAR(0.5 * (minus + plus), 0.5 * (first_minus + first_plus), 0.1 * 0.5 * (first_minus + first_plus))
        << rows[4 * p][0];
  }
  // The cross term alone: in e(+,+) + e(-,-) - e(+,-) - e(-,+) of the four c_smax combinations the
  // squares cancel, leaving 2 C (eps+ - eps-)^2 with C = (1/T) int (100)^2 dsoc/dln c_smax_p dsoc/dln c_smax_n dt.
  auto figures = [&](const std::string& id) {
    std::ifstream row(dir / "robustness.rows" / (id + ".json"));
    return nlohmann::json::parse(row)["figures"];
  };
  const auto nominal = figures("nominal");
  auto e = [&](const char* id) { return figures(id)["soc_estimate_mse_pct2"].get<double>(); };
  const double double_difference = e("c_smax_p_p20_c_smax_n_p20") + e("c_smax_p_m20_c_smax_n_m20") -
                                   e("c_smax_p_p20_c_smax_n_m20") - e("c_smax_p_m20_c_smax_n_p20");
  const double gap = std::log(1.2) - std::log(0.8);
  const double cross = 2 * nominal["soc_sensitivity_cross_c_smax_p_c_smax_n"].get<double>() * gap * gap;
  EXPECT_GT(std::abs(cross), 1e-3);
  EXPECT_NEAR(double_difference, cross, 0.25 * std::abs(cross));
  // The dual filter's estimate is the nominal filter's (the same samples, the same recursion).
  EXPECT_LT(nominal["soc_sensitivity_value_difference"].get<double>(), 1e-10);
  EXPECT_TRUE(fs::exists(dir / "robustness-table.md"));
  // Run again: every row is reused.
  const auto again = fchps("robustness --set run.t_end_s=60 --out " + dir.string());
  EXPECT_NE(again.output.find("ran 0, reused 29"), std::string::npos) << again.output;
  // Other settings in the same directory are refused rather than mixed.
  const auto other = fchps("robustness --set run.t_end_s=70 --out " + dir.string());
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.output.find("other settings"), std::string::npos) << other.output;
}

}  // namespace
