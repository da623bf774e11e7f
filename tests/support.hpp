// Test helpers: run a model and read recorded columns.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "framework/recorder.hpp"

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

}  // namespace fchps::testing
