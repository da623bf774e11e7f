#include "systems/scenarios.hpp"

#include "components/reference/heat2d.hpp"
#include "components/reference/robertson.hpp"
#include "framework/text.hpp"

namespace fchps {

static SolverOptions options(double t_end, double interval, double rtol, double atol) {
  SolverOptions o;
  o.t_end = t_end;
  o.output_interval = interval;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> list = [] {
    std::vector<Scenario> s;
    s.push_back({"rlc", "1 V step at 1 ms into a series RLC circuit (underdamped); the current main job",
                 build_rlc_step, options(0.02, 1e-4, 1e-8, 1e-10), {"step.y", "c.v", "l.i", "r.p.v"}});
    s.push_back({"rc", "10 V source charging 1 mF through 1 kOhm", build_rc_charge, options(5.0, 0.05, 1e-8, 1e-10),
                 {"c.v", "r.p.i"}});
    s.push_back({"rc_pi", "sampled PI controller (Ts = 50 ms) regulating an RC circuit to 5 V", build_rc_sampled_pi,
                 options(5.0, 0.05, 1e-8, 1e-10), {"pi.u", "c.v", "r.p.i"}});
    s.push_back({"supercap-bus",
                 "constant-power load fed by a supercapacitor through the DC/DC converter, PI on the bus voltage",
                 build_supercap_bus, options(10.0, 0.01, 1e-8, 1e-8),
                 {"bus.v", "supercap.v", "converter.I_conv", "pi.u", "demand.y", "load_energy.y", "esr_loss_energy.y",
                  "damper_loss_energy.y"}});
    {
      SolverOptions o = options(4e10, 0, 1e-4, 1e-6);
      o.init = InitMode::Given;
      o.stop_at_end = false;  // as idaRoberts_klu: step past the last output and interpolate
      for (int k = 0; k < 12; ++k) o.output_times.push_back(0.4 * std::pow(10.0, k));
      s.push_back({"robertson", "Robertson kinetics DAE (SUNDIALS idaRoberts_klu)",
                   [] { return std::unique_ptr<Component>(std::make_unique<reference::Robertson>("robertson")); }, o,
                   {"*"}});
    }
    {
      SolverOptions o = options(10.24, 0, 0.0, 1e-8);
      o.output_times = {0.01, 0.02, 0.04, 0.08, 0.16, 0.32, 0.64, 1.28, 2.56, 5.12, 10.24};
      s.push_back({"heat2d", "2-D heat equation DAE on a 10x10 grid (SUNDIALS idaHeat2D_klu)",
                   [] { return std::unique_ptr<Component>(std::make_unique<reference::Heat2D>("heat", 10)); }, o,
                   {"*"}});
    }
    return s;
  }();
  return list;
}

const Scenario& find_scenario(const std::string& name) {
  std::vector<std::string> names;
  for (const auto& s : scenarios()) {
    if (s.name == name) return s;
    names.push_back(s.name);
  }
  std::string msg = "unknown scenario '" + name + "'";
  const auto near = close_matches(name, names);
  msg += near.empty() ? " (known: " + join_names(names) + ")" : "; did you mean " + join_names(near) + "?";
  throw ModelError(msg);
}

}  // namespace fchps
