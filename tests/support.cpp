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

SolverOptions tight(double t_end, double output_interval) {
  SolverOptions o;
  o.t_end = t_end;
  o.output_interval = output_interval;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

std::vector<double> local_residuals(const AtomicComponent& c, const std::map<std::string, double>& x,
                                    const std::map<std::string, double>& xp) {
  const Assembly a = Assembly::isolated(c);
  std::vector<double> y(a.size(), 0.0), yp(a.size(), 0.0), r(a.equation_count());
  for (const auto& [name, v] : x) y.at(a.find(name)) = v;
  for (const auto& [name, v] : xp) yp.at(a.find(name)) = v;
  a.residual(0.0, y.data(), yp.data(), r.data());
  return r;
}

double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::max(std::abs(reference), 1e-300);
}

}  // namespace fchps::testing
