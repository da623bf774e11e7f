// `fchps tune`: a 2-generation smoke run of the GA (shortened manoeuvre), its
// restart from stored rows, its reproducibility by seed, and bad input.
#include "fchps/app/tune.hpp"

#include "fchps/app/cli.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using namespace fchps;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fchps_tune_test_" + name);
  fs::remove_all(dir);
  return dir;
}

// Short for CI: 12 s with the step at 10 s (most of the cost is in the first
// second after the step), 4 individuals, 2 generations.
TuneOptions smoke(const fs::path& dir, int generations) {
  TuneOptions o;
  o.generations = generations;
  o.population = 4;
  o.seed = 7;
  o.sets = {{"run.t_end_s", "12"}};
  o.out_dir = dir.string();
  o.plot = false;
  return o;
}

void expect_same_history(const std::vector<TuneGeneration>& a, const std::vector<TuneGeneration>& b,
                         std::size_t count) {
  ASSERT_GE(a.size(), count);
  ASSERT_GE(b.size(), count);
  for (std::size_t k = 0; k < count; ++k) {
    EXPECT_EQ(a[k].generation, b[k].generation);
    EXPECT_EQ(a[k].evaluations, b[k].evaluations);
    EXPECT_EQ(a[k].best.cost, b[k].best.cost) << "generation " << k;
    EXPECT_EQ(a[k].best.log10_q_I, b[k].best.log10_q_I) << "generation " << k;
    EXPECT_EQ(a[k].best.log10_q_soc, b[k].best.log10_q_soc) << "generation " << k;
    EXPECT_EQ(a[k].mean_cost, b[k].mean_cost) << "generation " << k;
  }
}

TEST(Tune, SmokeRunRestartsFromRowsAndReproducesBySeed) {
  const fs::path dir = scratch("a");
  std::ostringstream log;
  const TuneOptions o = smoke(dir, 2);
  const TuneResult first = tune(o, log);

  // 2 generations after the initial population; the best is a real run's cost.
  ASSERT_EQ(first.history.size(), 3u) << log.str();
  EXPECT_EQ(first.evaluations, 3 * o.population);
  EXPECT_TRUE(std::isfinite(first.best.cost));
  EXPECT_GT(first.best.cost, 0.0);
  EXPECT_LT(first.best.cost, o.penalty) << log.str();
  EXPECT_LE(first.best.cost, first.history.front().best.cost);
  for (std::size_t k = 1; k < first.history.size(); ++k)
    EXPECT_LE(first.history[k].best.cost, first.history[k - 1].best.cost);
  EXPECT_GE(first.best.log10_q_I, o.log10_q_I_min);
  EXPECT_LE(first.best.log10_q_I, o.log10_q_I_max);
  EXPECT_GE(first.best.log10_q_soc, o.log10_q_soc_min);
  EXPECT_LE(first.best.log10_q_soc, o.log10_q_soc_max);
  EXPECT_TRUE(std::isfinite(first.paper_cost));
  EXPECT_GT(first.paper_cost, 0.0);
  EXPECT_GT(first.simulations, 0);
  EXPECT_EQ(first.prefetch_misses, 0) << "every generation should run as one batch";

  // The files: a history row per generation, best.json with both weight sets.
  std::ifstream history(dir / "history.csv");
  int lines = 0;
  for (std::string line; std::getline(history, line);) ++lines;
  EXPECT_EQ(lines, 1 + 3);
  std::ifstream best_file(dir / "best.json");
  const auto best = nlohmann::json::parse(best_file);
  EXPECT_EQ(best["best"]["cost"].get<double>(), first.best.cost);
  EXPECT_EQ(best["paper"]["q_soc"].get<double>(), 0.143);
  EXPECT_EQ(best["paper"]["r_D"].get<double>(), 1e6);
  EXPECT_EQ(best["algorithm"], "sga");
  EXPECT_TRUE(fs::is_directory(dir / "evaluations.rows"));

  // A restart reads every evaluation back: nothing simulated, the same answer.
  std::ostringstream log2;
  const TuneResult again = tune(o, log2);
  EXPECT_EQ(again.simulations, 0) << log2.str();
  EXPECT_EQ(again.best.cost, first.best.cost);
  EXPECT_EQ(again.best.log10_q_I, first.best.log10_q_I);
  EXPECT_EQ(again.best.log10_q_soc, first.best.log10_q_soc);
  EXPECT_EQ(again.paper_cost, first.paper_cost);
  expect_same_history(again.history, first.history, first.history.size());

  // The same seed in a fresh directory simulates the same points again: one
  // generation is the first two history rows of the run above.
  const fs::path fresh = scratch("b");
  TuneOptions o1 = smoke(fresh, 1);
  o1.compare_paper = false;
  std::ostringstream log3;
  const TuneResult replay = tune(o1, log3);
  EXPECT_GT(replay.simulations, 0);  // a child equal to a parent is read back, not simulated
  EXPECT_LE(replay.simulations, 2 * o.population);
  expect_same_history(replay.history, first.history, 2);

  fs::remove_all(dir);
  fs::remove_all(fresh);
}

int command(const std::vector<std::string>& args, std::string* err_text = nullptr) {
  std::ostringstream out, err;
  std::vector<std::string> words = {"fchps", "tune"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  const int status = fchps_main(static_cast<int>(argv.size()), argv.data(), out, err);
  if (err_text) *err_text = err.str();
  return status;
}

TEST(Tune, BadInputIsRefusedWithStatus2) {
  std::string err;
  EXPECT_EQ(command({"--frobnicate"}, &err), 2);
  EXPECT_NE(err.find("not expected: --frobnicate"), std::string::npos) << err;
  EXPECT_EQ(command({"--generations", "ten"}, &err), 2);
  EXPECT_NE(err.find("--generations: Value ten"), std::string::npos) << err;
  EXPECT_EQ(command({"--generations"}, &err), 2);
  EXPECT_NE(err.find("--generations"), std::string::npos) << err;
  EXPECT_NE(err.find("missing"), std::string::npos) << err;
  EXPECT_EQ(command({"--population", "1"}, &err), 2);
  EXPECT_NE(err.find("at least 2 for sga"), std::string::npos) << err;
  EXPECT_EQ(command({"--population", "5"}, &err), 2);
  EXPECT_NE(err.find("even for sga"), std::string::npos) << err;
  EXPECT_EQ(command({"--algorithm", "cmaes", "--population", "4"}, &err), 2);
  EXPECT_NE(err.find("at least 5 for cmaes"), std::string::npos) << err;
  EXPECT_EQ(command({"--algorithm", "pso"}, &err), 2);
  EXPECT_NE(err.find("expected sga or cmaes"), std::string::npos) << err;
  EXPECT_EQ(command({"--log10-q-I", "3:1"}, &err), 2);
  EXPECT_EQ(command({"--set", "power_ctrl.r_D=1"}, &err), 2);
  EXPECT_NE(err.find("R = 1e6"), std::string::npos) << err;
  EXPECT_EQ(command({"--scenario", "no-such-scenario", "--out", scratch("bad").string()}, &err), 2);
  EXPECT_EQ(command({"--set", "run.t_end_z=3", "--out", scratch("bad").string()}, &err), 2);
  EXPECT_EQ(command({"--help"}), 0);
}

// Each generation as one batch on MPI workers: the same history as the
// serial tuning, bit for bit, and the rows say which rank ran them.
TEST(Tune, MpiGenerationsEqualTheSerialRun) {
  const fs::path serial = scratch("serial"), parallel = scratch("mpi");
  const std::string args = " tune --generations 2 --population 4 --seed 7 --set run.t_end_s=12 --no-plot --out ";
  auto run = [](const std::string& cmd) {
    auto r = fchps::testing::shell(cmd);
    return std::make_pair(r.status, r.output);
  };
  auto [status, out] = run(std::string(FCHPS_CLI) + args + serial.string());
  ASSERT_EQ(status, 0) << out;
  std::tie(status, out) = run("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + std::string(FCHPS_MPIEXEC) +
                              " --oversubscribe -np 2 " + FCHPS_CLI + args + parallel.string() + " --mpi");
  ASSERT_EQ(status, 0) << out;
  auto text = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(text(serial / "history.csv"), text(parallel / "history.csv"));
  EXPECT_EQ(nlohmann::json::parse(text(parallel / "best.json"))["prefetch_misses"], 0);
  int rows = 0, on_worker = 0;
  for (const auto& e : fs::directory_iterator(parallel / "evaluations.rows")) {
    ++rows;
    on_worker += nlohmann::json::parse(text(e.path())).value("rank", 0) == 1;
  }
  EXPECT_GE(rows, 5);  // the paper's point and at least the initial population
  EXPECT_EQ(on_worker, rows) << "every run, the paper's included, ran on rank 1";
}

}  // namespace
