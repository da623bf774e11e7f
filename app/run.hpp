// One run as a library call. A run target is a scenario file (a system with
// its settings, systems/scenarios/*.toml), a model file (a topology from the
// library, systems/models/*.toml or any path) or a built-in system with its
// defaults. Its settings come from the file and from `--set`, every key
// checked against what the system declares; the command line's `run`, the
// sweeps, the robustness study, the tuner and Python all go through here,
// so a row of a sweep means exactly what `fchps run` prints.
#pragma once

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fchps/framework/recorder.hpp"
#include "fchps/framework/registry.hpp"
#include "fchps/framework/solver.hpp"

namespace fchps {

// A bad command line or request (unknown key, malformed value): exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using KeyValues = std::vector<std::pair<std::string, std::string>>;

// What a name on the command line stands for.
struct Target {
  enum class Kind { Scenario, Model, System };
  Kind kind = Kind::System;
  std::string name;         // as listed ("sim1", "fchps", "fchps-model")
  std::string path;         // the file (scenario and model files)
  std::string system;       // the built-in system (scenarios and systems)
  std::string description;
  const char* kind_name() const;
};
// The bundled scenario and model files ($FCHPS_SCENARIO_DIR, $FCHPS_MODEL_DIR
// override), and every target: scenario files, model files, systems.
std::string scenario_dir();
std::string model_dir();
std::vector<Target> list_targets();
// A name (a scenario file first, then a model file, then a system) or a path
// ending in .toml. UsageError naming close matches.
Target find_target(const std::string& name);

struct RunRequest {
  std::string scenario;             // the target: a name or a .toml path
  KeyValues sets;                   // `--set key=value`, in order
  std::vector<std::string> record;  // empty: the system's default
  std::string out_dir;              // results.csv and summary.json; empty: nothing written
  // Called with the run's recorder when the run has ended (a failed one
  // too, with the rows before the failure): how Python takes the results.
  std::function<void(const Recorder&)> recorded;
};

struct RunOutcome {
  // status: ok | stopped (a component's protective stop before t_end) |
  // interrupted (SIGINT, SIGTERM) | failed (the solver, or a write)
  std::string scenario, status = "ok", message, stop_reason;
  std::string system;  // the system the target built
  double t_end = 0, t_reached = 0;
  SolverStats stats;
  long unknowns = 0, differential = 0, jacobian_nonzeros = 0, components = 0, recorded = 0;
  Figures figures;  // the system's summary figures
  Roles roles;      // what its signals are (for plots)
  std::vector<std::string> warnings;  // Simulation::warnings(), each once
};

// Bounds on what one run may produce, so that a typo (an output interval of
// 1e-12 s) is refused instead of filling the disk: run.max_rows, run.max_events.
struct RunLimits {
  long max_rows = 1000000;
  long max_events = 10000000;
};

// A target's model and options with every given value applied and checked.
struct PreparedRun {
  Target target;
  GivenValues given;
  SystemBuild build;                // the model, its options (run.* applied), record, roles, figures
  std::vector<SettingRow> settings; // the system's settings, the parameters and the run settings, with values
  std::vector<std::string> record;  // what is recorded: the request's or the default, plus what figures need
  RunLimits limits;
};
PreparedRun prepare_run(const RunRequest& request);
// Its assembly (a model file's structure errors name the file) and its
// recorder (what it records, the system's derived columns; CSV if a path).
Assembly assemble(const PreparedRun& prepared);
std::unique_ptr<Recorder> make_recorder(const PreparedRun& prepared, const Assembly& assembly, const std::string& csv);

// Everything run_scenario checks before it simulates: the target, every key
// and value, the recorded names, the flattened model's structure and the
// solver options. Throws UsageError naming the problem; runs nothing.
// Studies call it for each planned run, so a typo is refused at once rather
// than hours later as a row of errors on a cluster.
void check_run(const RunRequest& request);

// Runs one target. Bad input throws UsageError or ModelError before anything
// runs (and before an earlier run's files in out_dir are touched); a solver
// failure is an outcome with status "failed" and its message (results up to
// it are kept). With out_dir, the folder is locked for the run, summary.json
// says "running" until the run ends, then is replaced whole; a failed write
// of results.csv ends the run as failed, of summary.json throws OutputError.
RunOutcome run_scenario(const RunRequest& request);

// The exit status of an outcome: 0 ok, 1 failed or stopped, 130 interrupted.
int exit_status(const RunOutcome& outcome);

// Command-line numbers: the whole text must be the number, else a
// UsageError naming the flag ("--seeds: 'abc' is not a number").
double parse_number(const std::string& flag, const std::string& text);
long parse_integer(const std::string& flag, const std::string& text);
// "key=value" of a --set (UsageError for anything else).
std::pair<std::string, std::string> parse_set(const std::string& text);
// The shortest text that reads back as v exactly: how studies pass computed values through --set.
std::string exact_text(double v);

// The solver statistics as summary.json and sweep rows record them.
nlohmann::ordered_json solver_stats_json(const SolverStats& stats);

// summary.json of one outcome.
std::string summary_json(const RunOutcome& outcome);

// A number for a CSV cell of the studies' tables: 17 digits, null for NaN and infinities.
std::string json_number(double v);

// The code version stamped into results: git describe at build time
// (generated by cmake/version.cmake).
const char* code_version();

}  // namespace fchps
