// Test helpers: run a model and read recorded columns.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fchps/app/run.hpp"
#include "fchps/framework/recorder.hpp"

namespace fchps::testing {

struct Run {
  std::unique_ptr<Component> model;
  std::unique_ptr<Assembly> assembly;
  std::unique_ptr<Recorder> recorder;
  std::unique_ptr<Simulation> simulation;
  std::vector<double> column(const std::string& name) const { return recorder->column(name); }
  const std::vector<double>& times() const { return recorder->times(); }
};

// Flattens, records `record` and runs to options.t_end.
Run simulate(std::unique_ptr<Component> model, const SolverOptions& options, const std::vector<std::string>& record);

double relative_error(double value, double reference);

// A shell command's exit status and everything it printed (stderr too).
struct CommandResult {
  int status;
  std::string output;
};
CommandResult shell(const std::string& command);
#ifdef FCHPS_CLI
// This build's fchps program with `args` (one shell string).
inline CommandResult fchps_cli(const std::string& args) { return shell(std::string(FCHPS_CLI) + " " + args); }
#endif

// A run target (scenario file, model file or built-in system) prepared as
// `fchps run` prepares it: its model, options, record, roles and figures.
PreparedRun prepare(const std::string& target, const KeyValues& sets = {});
// Every target `fchps list` shows.
std::vector<std::string> all_targets();

// Prepares, records what the target records and runs it; the figures too.
struct TargetRun {
  PreparedRun prepared;
  std::unique_ptr<Assembly> assembly;
  std::unique_ptr<Recorder> recorder;
  std::unique_ptr<Simulation> sim;
  Figures figures;
  double figure(const std::string& name) const;  // NaN and a test failure if absent
  std::vector<double> column(const std::string& name) const { return recorder->column(name); }
};
std::unique_ptr<TargetRun> run_target(const std::string& target, const KeyValues& sets = {});

// AD against central finite differences (row-scaled, <= 1e-6) and a dense
// check that the traced pattern holds every dependency, at a seeded random
// point (unknowns = nominal x U(0.5, 1.5)); gtest expectations.
void expect_jacobian_matches(Assembly& a, unsigned seed);

// Tight tolerances (rtol 1e-10, atol 1e-12) for comparisons with analytic solutions.
SolverOptions tight(double t_end, double output_interval);

// Residuals of one component alone at local values given by variable name.
std::vector<double> local_residuals(const AtomicComponent& c, const std::map<std::string, double>& x,
                                    const std::map<std::string, double>& xp = {});

}  // namespace fchps::testing
