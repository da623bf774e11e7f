#include "support.hpp"

#include <cmath>

namespace fchps::testing {

Run simulate(std::unique_ptr<Component> model, const SolverOptions& options, const std::vector<std::string>& record) {
  Run run;
  run.model = std::move(model);
  run.assembly = std::make_unique<Assembly>(*run.model);
  run.recorder = std::make_unique<Recorder>(*run.assembly, record);
  run.simulation = std::make_unique<Simulation>(*run.assembly, options);
  run.simulation->add_observer(run.recorder.get());
  run.simulation->run();
  return run;
}

double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::max(std::abs(reference), 1e-300);
}

}  // namespace fchps::testing
