#include "fchps/app/tune.hpp"

#include "fchps/app/files.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "fchps/framework/install_paths.hpp"
#include "fchps/framework/text.hpp"
#include "fchps/app/sweep.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace fchps {

namespace {

const char* kQIKey = "power_ctrl.q_I_conv_per_A2";
const char* kQSocKey = "power_ctrl.q_soc";
const char* kRKey = "power_ctrl.r_D";

std::string printf_double(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}
std::string short_number(double v) { return printf_double("%.4g", v); }

// FNV-1a: a hash that is the same on every machine and every run (std::hash is not promised to be).
std::string context_hash(const KeyValues& sets) {
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& [k, v] : sets)
    for (char ch : k + "=" + v + ";") h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return std::string(buffer, 8);
}

// One cost evaluation = one sweep row under DIR/evaluations.rows/.
class Evaluator {
 public:
  Evaluator(const TuneOptions& o, std::ostream& log, std::function<void()> on_evaluation)
      : o_(o), log_(log), manifest_((fs::path(o.out_dir) / "evaluations.json").string()),
        context_(o.sets.empty() ? "" : context_hash(o.sets)), on_evaluation_(std::move(on_evaluation)) {}

  struct Outcome {
    double cost;
    bool simulated;
    std::string status, message;
  };

  // The run of one point: the id holds the exact weights (%a: every bit), so equal weights are one row.
  SweepItem item_for(double log10_q_I, double log10_q_soc) const {
    const double q_I = std::pow(10.0, log10_q_I), q_soc = std::pow(10.0, log10_q_soc);
    SweepItem item;
    item.id = stable_id(o_.scenario + (context_.empty() ? "" : " " + context_) + " qI=" +
                        printf_double("%a", q_I) + " qsoc=" + printf_double("%a", q_soc));
    item.scenario = o_.scenario;
    item.sets = o_.sets;
    item.sets.emplace_back(kQIKey, exact_text(q_I));
    item.sets.emplace_back(kQSocKey, exact_text(q_soc));
    item.sets.emplace_back(kRKey, exact_text(kTuneR));
    item.tags = {{"study", "tune"}, {"log10_q_I", log10_q_I}, {"log10_q_soc", log10_q_soc}};
    return item;
  }

  // A generation's points, evaluated as one batch through the runner (in
  // parallel under MPI) before the algorithm asks for them one by one.
  void prefetch(const std::vector<pagmo::vector_double>& points, const BatchRunner& batch) {
    std::vector<SweepItem> todo;
    std::set<std::string> seen;
    for (const auto& x : points) {
      SweepItem item = item_for(x[0], x[1]);
      if (!seen.insert(item.id).second) continue;
      const json row = read_row(manifest_, item.id);
      if (row.is_null() || !row_matches(row, item)) todo.push_back(std::move(item));
    }
    batch(todo, [&](std::size_t k, const json& row) {
      write_row(manifest_, row);
      fresh_.insert(todo[k].id);
    });
  }

  // While recording, evaluate() only notes the points the algorithm asks for.
  bool recording = false;
  std::vector<pagmo::vector_double> requested;

  // log10 weights -> cost; `search` says whether it counts as an evaluation of the search.
  Outcome evaluate(double log10_q_I, double log10_q_soc, bool search) {
    if (recording) {
      requested.push_back({log10_q_I, log10_q_soc});
      return {o_.penalty, false, "recorded", ""};
    }
    const double q_I = std::pow(10.0, log10_q_I), q_soc = std::pow(10.0, log10_q_soc);
    const SweepItem item = item_for(log10_q_I, log10_q_soc);

    json row = read_row(manifest_, item.id);
    bool simulated = fresh_.erase(item.id) > 0;  // run by prefetch for this very request
    if (row.is_null() || !row_matches(row, item)) {  // not prefetched: run it now
      row = run_item(item);
      write_row(manifest_, row);
      simulated = true;
      if (search && generation > 0) ++prefetch_misses;
    }
    if (simulated) {
      ++simulations;
      if (search) ++search_simulations;
    }
    Outcome out{o_.penalty, simulated, row.value("status", "error"), row.value("message", "")};
    if (search && row.contains("stats") && timed_.insert(item.id).second)  // a repeated point ran once
      evaluation_time_s += row["stats"].value("wall_time_s", 0.0);
    const json figures = row.value("figures", json::object());
    const auto cost = figures.find("lambda_cost");
    const bool finite = cost != figures.end() && cost->is_number() && std::isfinite(cost->get<double>());
    if (out.status == "ok" && finite) {
      out.cost = cost->get<double>();
    } else {
      if (out.status == "ok") out.message = "no finite lambda_cost";
      if (search) ++penalised;
      // The row keeps the solver's whole diagnostic; the log line its start.
      const std::string brief = out.message.size() > 100 ? out.message.substr(0, 100) + "..." : out.message;
      notice("penalised: q_I=" + short_number(q_I) + " q_soc=" + short_number(q_soc) + ": " + out.status + " (" +
             brief + "), cost " + short_number(o_.penalty));
    }
    if (search) {
      ++evaluations;
      trace.push_back({generation, log10_q_I, log10_q_soc, q_I, q_soc, out.cost, out.status, out.simulated, item.id});
      if (out.cost < best.cost) best = {log10_q_I, log10_q_soc, out.cost};
      if (on_evaluation_) on_evaluation_();
    }
    return out;
  }

  // Messages between progress-bar redraws start on a fresh line.
  void notice(const std::string& text) {
    if (o_.progress_bar) log_ << "\r\033[K";
    log_ << text << "\n";
  }

  struct Trace {
    int generation;
    double log10_q_I, log10_q_soc, q_I, q_soc, cost;
    std::string status;
    bool simulated;
    std::string id;
  };
  std::vector<Trace> trace;
  TunePoint best{0, 0, std::numeric_limits<double>::infinity()};
  int generation = 0;
  long evaluations = 0, simulations = 0, search_simulations = 0, penalised = 0;
  long prefetch_misses = 0;  // points of a generation the batch did not foresee (0 unless pagmo changes)
  double evaluation_time_s = 0;  // the simulations' own wall time, stored rows included

 private:
  const TuneOptions& o_;
  std::ostream& log_;
  std::string manifest_, context_;
  std::function<void()> on_evaluation_;
  std::set<std::string> timed_;
  std::set<std::string> fresh_;  // ids prefetch simulated, not yet asked for
};

// The pagmo problem: minimise the cost over the log10 weights. pagmo copies
// problems, so the state lives behind a shared pointer.
struct WeightProblem {
  std::shared_ptr<Evaluator> evaluator;
  std::vector<double> lower, upper;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    return {evaluator->evaluate(x[0], x[1], true).cost};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {lower, upper}; }
  std::string get_name() const { return "fchps LQ weights (log10 q_I_conv, log10 q_soc)"; }
};

pagmo::algorithm make_algorithm(const TuneOptions& o) {
  const unsigned seed = o.seed + 1u;  // another stream than the initial population's
  if (o.algorithm == "cmaes")
    // One generation per evolve call; memory keeps the adapted mean, covariance
    // and step between calls, force_bounds keeps every sample in the box.
    return pagmo::algorithm{pagmo::cmaes(1, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, true, true, seed)};
  // Real-coded GA: SBX crossover, polynomial mutation with probability 1/dimension.
  // pagmo's default mutation rate (0.02) suits long chromosomes: with two genes
  // the search would hardly leave the initial population's coordinates.
  return pagmo::algorithm{pagmo::sga(1, 0.9, 10.0, 0.5, 20.0, 2, "sbx", "polynomial", "tournament", seed)};
}

void check_options(const TuneOptions& o) {
  if (o.algorithm != "sga" && o.algorithm != "cmaes")
    throw UsageError("--algorithm: expected sga or cmaes, got '" + o.algorithm + "'");
  if (o.generations < 1) throw UsageError("--generations must be at least 1");
  const int min_population = o.algorithm == "cmaes" ? 5 : 2;
  if (o.population < min_population)
    throw UsageError("--population must be at least " + std::to_string(min_population) + " for " + o.algorithm +
                     ", got " + std::to_string(o.population));
  if (o.algorithm == "sga" && o.population % 2 != 0)
    throw UsageError("--population must be even for sga (its SBX crossover pairs the parents), got " +
                     std::to_string(o.population));
  auto check_range = [](const char* flag, double lo, double hi) {
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi && lo >= -12 && hi <= 12))
      throw UsageError(std::string(flag) + ": need -12 <= min < max <= 12, got " + short_number(lo) + ":" +
                       short_number(hi));
  };
  check_range("--log10-q-I", o.log10_q_I_min, o.log10_q_I_max);
  check_range("--log10-q-soc", o.log10_q_soc_min, o.log10_q_soc_max);
  if (!(std::isfinite(o.penalty) && o.penalty > 0)) throw UsageError("--penalty must be a positive number");
  for (const auto& [key, value] : o.sets)
    if (key == kQIKey || key == kQSocKey || key == kRKey)
      throw UsageError("--set " + key + ": tune searches q_I_conv and q_soc and keeps R = 1e6; set other keys only");
  // The scenario and every override are checked once here, not penalised in every evaluation.
  check_run({o.scenario, o.sets, {}, ""});
}

class Progress {
 public:
  Progress(const TuneOptions& o, std::ostream& log) : o_(o), log_(log) {}
  void set_generation(int g) { generation_ = g; }
  // On a terminal: the bar, redrawn after every evaluation.
  void redraw(const Evaluator& e) {
    if (!o_.progress_bar) return;
    const long total = static_cast<long>(o_.generations + 1) * o_.population;
    const int width = 24, filled = static_cast<int>(width * std::min(1.0, double(e.evaluations) / double(total)));
    log_ << "\r\033[Kgeneration " << generation_ << "/" << o_.generations << " [" << std::string(filled, '#')
         << std::string(width - filled, '.') << "] " << e.evaluations << " evaluations, best "
         << short_number(e.best.cost) << std::flush;
  }
  // Elsewhere: one line per generation.
  void generation_done(const Evaluator& e, const TuneGeneration& g) {
    if (o_.progress_bar) return redraw(e);
    log_ << "generation " << g.generation << "/" << o_.generations << ": " << g.evaluations << " evaluations ("
         << e.search_simulations << " simulated), best " << short_number(g.best.cost) << " at log10 q_I "
         << short_number(g.best.log10_q_I) << ", log10 q_soc " << short_number(g.best.log10_q_soc)
         << "; population mean " << short_number(g.mean_cost) << "\n";
  }
  void finish() {
    if (o_.progress_bar) log_ << "\n";
  }

 private:
  const TuneOptions& o_;
  std::ostream& log_;
  int generation_ = 0;
};

void write_history(const std::string& path, const std::vector<TuneGeneration>& history) {
  std::ostringstream out;
  out << std::setprecision(12)
      << "generation,evaluations,best_cost,best_log10_q_I_conv,best_log10_q_soc,population_mean_cost\n";
  for (const auto& g : history)
    out << g.generation << "," << g.evaluations << "," << g.best.cost << "," << g.best.log10_q_I << ","
        << g.best.log10_q_soc << "," << g.mean_cost << "\n";
  write_file_atomically(path, out.str());
}

void write_trace(const std::string& path, const std::vector<Evaluator::Trace>& trace) {
  std::ostringstream out;
  out << std::setprecision(12)
      << "evaluation,generation,log10_q_I_conv,log10_q_soc,q_I_conv_per_A2,q_soc,cost,status,simulated,id\n";
  for (std::size_t k = 0; k < trace.size(); ++k) {
    const auto& t = trace[k];
    out << k + 1 << "," << t.generation << "," << t.log10_q_I << "," << t.log10_q_soc << "," << t.q_I << ","
        << t.q_soc << "," << t.cost << "," << t.status << "," << (t.simulated ? 1 : 0) << "," << t.id << "\n";
  }
  write_file_atomically(path, out.str());
}

void write_best(const std::string& path, const TuneOptions& o, const TuneResult& r) {
  const json sets = sets_object(o.sets);
  const json j = {
      {"algorithm", o.algorithm},
      {"seed", o.seed},
      {"generations", o.generations},
      {"population", o.population},
      {"scenario", o.scenario},
      {"sets", sets},
      {"version", code_version()},
      {"cost", "lambda_cost = int (lambda_O2 - 2)^2 dt from the step [s]"},
      {"note", "R is fixed at 1e6: the LQ gain depends only on Q/R"},
      {"bounds_log10", {{"q_I_conv", {o.log10_q_I_min, o.log10_q_I_max}},
                        {"q_soc", {o.log10_q_soc_min, o.log10_q_soc_max}}}},
      {"best", {{"q_I_conv_per_A2", std::pow(10.0, r.best.log10_q_I)},
                {"q_soc", std::pow(10.0, r.best.log10_q_soc)},
                {"r_D", kTuneR},
                {"log10_q_I_conv", r.best.log10_q_I},
                {"log10_q_soc", r.best.log10_q_soc},
                {"cost", r.best.cost}}},
      {"paper", {{"q_I_conv_per_A2", kPaperQI}, {"q_soc", kPaperQSoc}, {"r_D", kTuneR},
                 {"cost", number_or_null(r.paper_cost)}}},
      {"evaluations", r.evaluations},
      {"simulations", r.simulations},
      {"penalised", r.penalised},
      {"prefetch_misses", r.prefetch_misses},
      {"penalty", o.penalty},
      {"wall_time_s", r.wall_time_s},
      {"evaluation_time_s", r.evaluation_time_s}};
  write_file_atomically(path, j.dump(1) + "\n");
}

// Debian's python has matplotlib; a failed plot is reported, never fatal.
void plot(const std::string& dir, std::ostream& log) {
  const std::string script = bundled_path("scripts/plot_tune.py", "scripts/plot_tune.py");
  const std::string cmd = "/usr/bin/python3 " + shell_quote(script) + " " + shell_quote(dir) + " 2>&1";
  std::string output;
  int status = -1;
  if (FILE* pipe = popen(cmd.c_str(), "r")) {
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
    status = pclose(pipe);
  }
  if (status == 0) log << output;
  else log << "plot failed (" << cmd << "):\n" << output << "(the tuning results above are complete)\n";
}

}  // namespace

TuneResult tune(const TuneOptions& o, std::ostream& log) {
  check_options(o);
  const auto start = std::chrono::steady_clock::now();
  fs::create_directories(o.out_dir);

  Progress progress(o, log);
  std::shared_ptr<Evaluator> evaluator;
  evaluator = std::make_shared<Evaluator>(o, log, [&] { progress.redraw(*evaluator); });

  log << "fchps tune: " << o.algorithm << ", population " << o.population << ", " << o.generations
      << " generations, seed " << o.seed << "; scenario " << o.scenario;
  for (const auto& [k, v] : o.sets) log << " --set " << k << "=" << v;
  log << "\n  cost: lambda_cost = int (lambda_O2 - 2)^2 dt from the step\n"
      << "  R = 1e6 fixed (the LQ gain depends only on Q/R); searching log10 q_I_conv in [" << o.log10_q_I_min << ", "
      << o.log10_q_I_max << "], log10 q_soc in [" << o.log10_q_soc_min << ", " << o.log10_q_soc_max << "]\n"
      << "  evaluations stored in " << rows_dir((fs::path(o.out_dir) / "evaluations.json").string()) << "\n";

  TuneResult r;
  r.paper_cost = std::nan("");
  pagmo::problem problem{WeightProblem{evaluator,
                                       {o.log10_q_I_min, o.log10_q_soc_min},
                                       {o.log10_q_I_max, o.log10_q_soc_max}}};
  auto record = [&](const pagmo::population& pop, int g) {
    double sum = 0;
    for (const auto& f : pop.get_f()) sum += f[0];
    TuneGeneration row{g, evaluator->evaluations, evaluator->best, sum / static_cast<double>(pop.size())};
    r.history.push_back(row);
    progress.generation_done(*evaluator, row);
  };
  const BatchRunner batch = o.batch ? o.batch : BatchRunner(run_items);
  // The initial population: its random points drawn first, then run as one
  // batch with the paper's weights.
  pagmo::population pop{problem, 0u, o.seed};
  std::vector<pagmo::vector_double> initial;
  for (int k = 0; k < o.population; ++k) initial.push_back(pop.random_decision_vector());
  {
    auto first = initial;
    if (o.compare_paper) first.push_back({std::log10(kPaperQI), std::log10(kPaperQSoc)});
    evaluator->prefetch(first, batch);
  }
  if (o.compare_paper) {
    const auto paper = evaluator->evaluate(std::log10(kPaperQI), std::log10(kPaperQSoc), false);
    if (paper.status == "error") throw UsageError("the paper's weights cannot run: " + paper.message);
    r.paper_cost = paper.status == "ok" ? paper.cost : std::nan("");
    log << "  paper Q = diag(10, 0.143), R = 1e6: cost " << short_number(paper.cost)
        << (paper.status == "ok" ? "" : " (penalised: " + paper.status + ")")
        << (paper.simulated ? "" : " (stored row)") << "\n";
  }

  for (const auto& x : initial) pop.push_back(x);
  record(pop, 0);
  pagmo::algorithm algorithm = make_algorithm(o);
  for (int g = 1; g <= o.generations; ++g) {
    evaluator->generation = g;
    progress.set_generation(g);
    const long before = evaluator->evaluations;
    // Each generation through the runner as one batch: a copy of the algorithm
    // (the same random state, so the same offspring) first only records the
    // points it would evaluate; they are run together, then the real step
    // reads their rows. Offspring depend on the parents' costs only.
    {
      pagmo::algorithm probe = algorithm;
      evaluator->recording = true;
      probe.evolve(pop);
      evaluator->recording = false;
      evaluator->prefetch(evaluator->requested, batch);
      evaluator->requested.clear();
    }
    pop = algorithm.evolve(pop);
    if (evaluator->evaluations == before) {  // CMA-ES stops sampling once its ftol/xtol is met
      evaluator->notice("converged after generation " + std::to_string(g - 1) + ": no new samples");
      break;
    }
    record(pop, g);
  }
  progress.finish();

  r.best = evaluator->best;
  r.evaluations = evaluator->evaluations;
  r.simulations = evaluator->simulations;
  r.penalised = evaluator->penalised;
  r.prefetch_misses = evaluator->prefetch_misses;
  r.evaluation_time_s = evaluator->evaluation_time_s;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const fs::path dir(o.out_dir);
  write_history((dir / "history.csv").string(), r.history);
  write_trace((dir / "evaluations.csv").string(), evaluator->trace);
  write_best((dir / "best.json").string(), o, r);

  const double q_I = std::pow(10.0, r.best.log10_q_I), q_soc = std::pow(10.0, r.best.log10_q_soc);
  log << "\n" << std::left << std::setw(16) << "" << std::setw(20) << "q_I_conv [1/A^2]" << std::setw(14)
      << "q_soc [-]" << std::setw(9) << "R" << "lambda_cost [s]\n";
  if (o.compare_paper)
    log << std::setw(16) << "paper" << std::setw(20) << short_number(kPaperQI) << std::setw(14)
        << short_number(kPaperQSoc) << std::setw(9) << "1e6"
        << (std::isfinite(r.paper_cost) ? short_number(r.paper_cost) : "failed") << "\n";
  log << std::setw(16) << ("tuned (" + o.algorithm + ")") << std::setw(20) << short_number(q_I) << std::setw(14)
      << short_number(q_soc) << std::setw(9) << "1e6" << short_number(r.best.cost) << std::right << "\n";
  if (o.compare_paper && std::isfinite(r.paper_cost) && r.paper_cost > 0)
    log << "tuned cost = " << short_number(100.0 * r.best.cost / r.paper_cost) << " % of the paper's\n";
  log << r.evaluations << " evaluations (" << evaluator->search_simulations << " simulated, the rest read back; "
      << r.penalised << " penalised) in " << short_number(r.wall_time_s) << " s; the simulations took "
      << short_number(r.evaluation_time_s) << " s when they ran\n"
      << "wrote " << (dir / "history.csv").string() << ", " << (dir / "evaluations.csv").string() << ", "
      << (dir / "best.json").string() << "\n";
  if (r.penalised == r.evaluations)
    log << "warning: every evaluation failed (see the penalised lines and the rows); check the --set overrides\n";
  if (o.plot) plot(o.out_dir, log);
  return r;
}

}  // namespace fchps
