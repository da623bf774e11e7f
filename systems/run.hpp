// One scenario run as a library call: the scenario's model and options with
// `--set` overrides applied, simulated, its figures collected. The command
// line's `run`, the sweep runner, the robustness study and the tuner all go
// through here, so a row of a sweep means exactly what `fchps run` prints.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "framework/solver.hpp"
#include "systems/scenarios.hpp"

namespace fchps {

// A bad command line or request (unknown key, malformed value): exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using KeyValues = std::vector<std::pair<std::string, std::string>>;

struct RunRequest {
  std::string scenario;
  KeyValues sets;                   // `--set key=value`, in order
  std::vector<std::string> record;  // empty: the scenario's default
  std::string out_dir;              // results.csv and summary.json; empty: nothing written
};

struct RunOutcome {
  std::string scenario, status = "ok", message, stop_reason;  // status: ok | failed
  double t_end = 0, t_reached = 0;
  SolverStats stats;
  long unknowns = 0, differential = 0, jacobian_nonzeros = 0, components = 0, recorded = 0;
  std::vector<std::pair<std::string, double>> figures;  // the scenario's summary figures
  double figure(const std::string& name) const;         // NaN when absent
};

// The scenario's model and options with the request's `--set` applied (for `fchps info`).
struct PreparedRun {
  const Scenario* scenario;
  std::unique_ptr<Component> model;
  SolverOptions options;
  Settings settings;  // the scenario settings the request chose
};
PreparedRun prepare_run(const RunRequest& request);

// Runs one scenario. Bad input (unknown scenario, key or value) throws
// UsageError or ModelError before anything runs; a solver failure is an
// outcome with status "failed" and its message (results up to it are kept).
RunOutcome run_scenario(const RunRequest& request);

// Command-line numbers: the whole text must be the number, else a
// UsageError naming the flag ("--set r.R: 'abc' is not a number").
double parse_number(const std::string& flag, const std::string& text);
long parse_integer(const std::string& flag, const std::string& text);

// The solver settings `--set` knows besides model parameters.
const std::vector<std::string>& solver_setting_keys();

// summary.json of one outcome.
std::string summary_json(const RunOutcome& outcome);

// JSON helpers shared by the writers of summaries and sweep rows.
std::string json_escape(const std::string& s);
std::string json_number(double v);  // null for NaN and infinities

// The code version stamped into results (git describe at configure time).
const char* code_version();

}  // namespace fchps
