#include "fchps/systems/hybrid_parts.hpp"

#include "fchps/components/control/continuous.hpp"
#include "fchps/components/control/math.hpp"
#include "fchps/components/control/sampled.hpp"
#include "fchps/components/fuelcell/air_flow_controller.hpp"
#include "fchps/framework/solver_settings.hpp"
#include "fchps/systems/fuelcell_systems.hpp"

namespace fchps {

const Fields<LoadProfile>& load_fields() {
  static const Fields<LoadProfile> fields = [] {
    Fields<LoadProfile> f;
    f.reals("time_s", &LoadProfile::time_s, "s", Range::closed(-1e9, 1e9), 1, "instants of the power request's steps")
        .reals("power_W", &LoadProfile::power_W, "W", Range::above(0, 1e7), 1, "power request from each instant on");
    f.check([](const LoadProfile& l, const Where& where) {
      if (l.power_W.size() != l.time_s.size()) where.fail("power_W", "needs one power per entry of time_s");
      for (std::size_t k = 1; k < l.time_s.size(); ++k)
        if (!(l.time_s[k] > l.time_s[k - 1])) where.fail("time_s", "must increase strictly");
    });
    return f;
  }();
  return fields;
}

const Fields<MeasurementNoise>& noise_fields() {
  static const Fields<MeasurementNoise> fields = [] {
    using N = MeasurementNoise;
    Fields<N> f;
    f.real("current_A", &N::current_A, "A", Range::closed(0, 1e3), "noise on the current sensors (0: none)")
        .real("voltage_V", &N::voltage_V, "V", Range::closed(0, 1e2), "noise on the pack voltage sensor (0: none)")
        .real("flow_kg_s", &N::flow_kg_s, "kg/s", Range::closed(0, 1.0), "noise on the compressor flow meter (0: none)")
        .real("sample_time_s", &N::sample_time_s, "s", Range::closed(1e-3, 1e3), "noise sample time")
        .integer("seed", &N::seed, 0, 2000000, "seed of the noise streams");
    return f;
  }();
  return fields;
}

Port& measured(Composite& sys, Port& signal, const std::string& name, double sigma, const MeasurementNoise& n,
               int stream) {
  if (sigma <= 0) return signal;
  auto& noise = sys.add<control::GaussianNoise>(name, sigma, n.sample_time_s,
                                                static_cast<uint64_t>(n.seed) * 1000 + static_cast<uint64_t>(stream),
                                                /*interpolate=*/true);
  sys.connect(signal, noise.u);
  return noise.y;
}

void add_air_flow_control(Composite& sys, fuelcell::FuelCellSystem& fc, const MeasurementNoise& noise) {
  auto& air_ctrl = sys.add<fuelcell::AirFlowController>("air_ctrl");
  sys.connect(fc.port("I_st"), air_ctrl.I_st);
  sys.connect(measured(sys, fc.port("W_cp"), "W_cp_noise", noise.flow_kg_s, noise, 1), air_ctrl.W_cp);
  sys.connect(air_ctrl.v_cm, fc.v_cm());
}

void add_lambda_cost(Composite& sys, fuelcell::FuelCellSystem& fc) {
  auto& lambda_error = sys.add<control::StaticFunction<control::SquaredDeviation>>("lambda_error",
                                                                                   control::SquaredDeviation{2.0});
  auto& lambda_cost = sys.add<control::Integrator>("lambda_cost", 1.0, 0.0, "s");  // the integral of (lambda_O2 - 2)^2
  sys.connect(fc.port("lambda_O2"), lambda_error.u);
  sys.connect(lambda_error.y, lambda_cost.u);
}

SolverOptions fuel_cell_start(double first_load_W, std::vector<std::string> more) {
  SolverOptions o = solver_options(1.0, 0.0);
  o.init = InitMode::SteadyState;
  o.steady_states = fuelcell::FuelCellSystem::steady_state_names("fc.");
  o.steady_states.insert(o.steady_states.end(), more.begin(), more.end());
  double v_st = 250.0;  // V, a first guess
  try {
    FuelCellSteadyStates steady;
    for (int pass = 0; pass < 3; ++pass) {
      o.start_values = steady.at(first_load_W / v_st);
      for (const auto& [name, value] : o.start_values)
        if (name == "fc.v_st") v_st = value;
    }
  } catch (const std::exception& e) {
    throw ModelError("the fuel cell has no steady state at the first load, " + number_text(first_load_W) +
                     " W (stack current " + number_text(first_load_W / v_st) + " A), to start from: " + e.what());
  }
  return o;
}

SolverOptions fuel_cell_start(double first_load_W, std::vector<std::string> more, const GivenValues& given,
                              const std::string& key) {
  try {
    return fuel_cell_start(first_load_W, std::move(more));
  } catch (const ModelError& e) {
    const std::string origin = given.origin(key);
    throw SettingError((origin == "default" ? "" : origin + ": ") + "'" + key + "': " + e.what());
  }
}

void add_fuel_cell_roles(Roles& roles, const std::string& plateaus, double cost_from_s) {
  roles.push_back({"lambda_O2", {"fc.lambda_O2"}});
  roles.push_back({"plateaus", {plateaus}});
  roles.push_back({"hydrogen.current", {"fc.I_st"}});
  roles.push_back({"cost", {"lambda_cost.y"}});
  roles.push_back({"cost.from_s", {number_text(cost_from_s)}});
}

}  // namespace fchps
