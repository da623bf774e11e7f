// Two library components composed in C++ against an installed fchps: a
// 1 mF capacitor charged to 10 V discharging through 1 kOhm (and the ground
// the network needs). v(t) = 10 exp(-t / RC), RC = 1 s. Also runs a bundled
// scenario by name, which the installed library must find under its prefix.
#include <cmath>
#include <cstdio>
#include <string>

#include <fchps/app/run.hpp>
#include <fchps/components/electrical/basic.hpp>
#include <fchps/framework/assembly.hpp>
#include <fchps/framework/recorder.hpp>
#include <fchps/framework/solver.hpp>

int main(int argc, char** argv) {
  using namespace fchps;
  Composite circuit("circuit");
  auto& c = circuit.add<electrical::Capacitor>("c", 1e-3, 10.0);
  auto& r = circuit.add<electrical::Resistor>("r", 1e3);
  auto& ground = circuit.add<electrical::Ground>("ground");
  circuit.connect(c.p, r.p);
  circuit.connect(c.n, r.n);
  circuit.connect(c.n, ground.p);

  Assembly assembly(circuit);
  SolverOptions options;
  options.t_end = 3.0;
  options.output_interval = 0.1;
  options.rtol = 1e-9;
  options.atol = 1e-12;
  Recorder recorder(assembly, {"c.v"});
  Simulation sim(assembly, options);
  sim.add_observer(&recorder);
  sim.run();

  const auto v = recorder.column("c.v");
  const auto& t = recorder.times();
  double worst = 0;
  for (std::size_t k = 0; k < t.size(); ++k) worst = std::fmax(worst, std::fabs(v[k] - 10.0 * std::exp(-t[k])) / 10.0);
  std::printf("rc_discharge: %zu rows, v(%g) = %.12g V (exact %.12g V), worst relative error %.3g\n", t.size(),
              t.back(), v.back(), 10.0 * std::exp(-t.back()), worst);
  if (t.size() < 30 || t.back() != 3.0 || worst > 1e-6) return 1;

  // The bundled scenarios: where the installed library looks for them.
  std::printf("scenario_dir %s\n", scenario_dir().c_str());
  if (argc > 1 && scenario_dir() != std::string(argv[1])) {
    std::printf("expected %s\n", argv[1]);
    return 1;
  }
  const RunOutcome o = run_scenario({"rc", {{"run.t_end_s", "1"}}, {"c.v"}, ""});
  std::printf("rc: %s at t = %g s\n", o.status.c_str(), o.t_reached);
  return o.status == "ok" && o.t_reached == 1.0 ? 0 : 1;
}
