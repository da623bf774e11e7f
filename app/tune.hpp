// `fchps tune`: the paper's genetic-algorithm tuning of the LQ power split
// (section 2.2), with pagmo2's sga (population 20) or CMA-ES.
//
// The LQ gain depends on Q and R only through Q/R, so R stays at the paper's
// 1e6 and the search is over (log10 q_I_conv, log10 q_soc). The cost is the
// scenario's `lambda_cost` figure, int (lambda_O2 - 2)^2 dt from the step,
// a quadrature state of the simulation. Every evaluation is a sweep row
// (systems/sweep.hpp) stored under DIR/evaluations.rows/, so a restart reads
// finished evaluations back instead of simulating them again.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "fchps/app/run.hpp"
#include "fchps/app/sweep.hpp"

namespace fchps {

struct TuneOptions {
  std::string algorithm = "sga";  // sga | cmaes
  int generations = 10;
  int population = 20;            // the paper's; sga: even and >= 2, cmaes: >= 5
  unsigned seed = 1;              // seeds the initial population and the algorithm
  std::string scenario = "step-30-35";
  KeyValues sets;                 // extra `--set` for every run (not the tuned weights)
  std::string out_dir = "results/tune";
  double log10_q_I_min = -2, log10_q_I_max = 4;      // q_I_conv [1/A^2]
  double log10_q_soc_min = -4, log10_q_soc_max = 2;  // q_soc [-]
  double penalty = 1e3;           // cost of a failed run or a non-finite cost
  bool compare_paper = true;      // also evaluate Q = diag(10, 0.143), R = 1e6
  bool progress_bar = false;      // one line rewritten with \r (a terminal) instead of log lines
  bool plot = true;               // DIR/history.png through scripts/plot_tune.py
  BatchRunner batch;              // runs each generation's batch; empty: serially here (MPI: WorkerPool::run)
};

// R is fixed; these are the paper's weights.
inline constexpr double kTuneR = 1e6;
inline constexpr double kPaperQI = 10.0, kPaperQSoc = 0.143;

struct TunePoint {
  double log10_q_I = 0, log10_q_soc = 0;
  double cost = 0;  // lambda_cost, or the penalty
};

struct TuneGeneration {
  int generation = 0;    // 0: the initial population
  long evaluations = 0;  // fitness evaluations so far (reused rows included)
  TunePoint best;        // best so far
  double mean_cost = 0;  // of the population after this generation
};

struct TuneResult {
  TunePoint best;
  std::vector<TuneGeneration> history;
  double paper_cost = 0;  // NaN when not evaluated
  long evaluations = 0;   // fitness evaluations of the search
  long simulations = 0;   // of them and the paper's, the ones actually simulated (not read back)
  long penalised = 0;
  long prefetch_misses = 0;  // points evaluated outside their generation's batch (expected 0)
  double wall_time_s = 0;        // of this call
  double evaluation_time_s = 0;  // the search's simulations, as stored in their rows (restart-proof)
};

// Runs the search, writes DIR/history.csv, DIR/evaluations.csv, DIR/best.json
// (and history.png) and returns the result. Bad options throw UsageError.
TuneResult tune(const TuneOptions& options, std::ostream& log);

}  // namespace fchps
