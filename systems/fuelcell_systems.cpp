#include "fchps/systems/fuelcell_systems.hpp"

#include "fchps/components/control/math.hpp"
#include "fchps/components/control/profiles.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/components/fuelcell/air_flow_controller.hpp"
#include "fchps/components/fuelcell/choices.hpp"
#include "fchps/components/fuelcell/fuel_cell_system.hpp"
#include "fchps/framework/solver_settings.hpp"
#include "fchps/systems/library.hpp"

namespace fchps {

std::unique_ptr<Component> build_fc_steady(double I_st, double v_cm, fuelcell::pukrushpan2004::Choices choices) {
  auto sys = std::make_unique<Composite>("fc_steady");
  auto& fc = sys->add<fuelcell::FuelCellSystem>("fc", choices);
  auto& load = sys->add<electrical::ConstantCurrent>("load", I_st);
  auto& ground = sys->add<electrical::Ground>("ground");
  auto& motor_voltage = sys->add<control::Constant>("v_cm", v_cm);
  // The load draws I_st from the stack's + pin back into its - pin.
  sys->connect(fc.p(), load.p);
  sys->connect(load.n, fc.n());
  sys->connect(fc.n(), ground.p);
  sys->connect(motor_voltage.y, fc.v_cm());
  return sys;
}

std::unique_ptr<Component> build_fc_step(fuelcell::pukrushpan2004::Choices choices) {
  auto sys = std::make_unique<Composite>("fc_step");
  auto& fc = sys->add<fuelcell::FuelCellSystem>("fc", choices);
  auto& demand = sys->add<control::PiecewiseConstant>("I_st", kFcStepTimes, kFcStepCurrents, "A");
  auto& load = sys->add<electrical::SignalCurrent>("load");
  auto& ground = sys->add<electrical::Ground>("ground");
  // Feed-forward compressor voltage (paper eq. 16).
  auto& ff = sys->add<control::StaticFunction<fuelcell::FeedForward>>("v_cm_ff", fuelcell::FeedForward{});
  sys->connect(demand.y, load.i);
  sys->connect(demand.y, ff.u);
  sys->connect(ff.y, fc.v_cm());
  sys->connect(fc.p(), load.p);
  sys->connect(load.n, fc.n());
  sys->connect(fc.n(), ground.p);
  return sys;
}

std::vector<std::pair<std::string, double>> fc_steady_values(double I_st) { return FuelCellSteadyStates().at(I_st); }

FuelCellSteadyStates::FuelCellSteadyStates() : model_(build_fc_steady()), assembly_(*model_) {}

std::vector<std::pair<std::string, double>> FuelCellSteadyStates::at(double I_st) {
  model_->set_parameter("load.I", I_st);
  model_->set_parameter("v_cm.k", fuelcell::feed_forward_v_cm(I_st));
  Simulation sim(assembly_, fc_options(1.0, 1.0));
  sim.initialize();
  std::vector<std::pair<std::string, double>> values;
  for (int k = 0; k < assembly_.size(); ++k) {
    const std::string& name = assembly_.unknowns()[k].name;
    if (name.rfind("fc.", 0) == 0) values.emplace_back(name, sim.y()[k]);
  }
  return values;
}

SolverOptions fc_options(double t_end, double output_interval) {
  // atol times each unknown's nominal (gas ports: 1e-3 Pa, 1e-10 kg/s).
  SolverOptions o = solver_options(t_end, output_interval, 1e-8, 1e-8);
  o.init = InitMode::SteadyState;
  o.steady_states = fuelcell::FuelCellSystem::steady_state_names("fc.");
  return o;
}

SolverOptions fc_steady_options() {
  SolverOptions o = fc_options(1e-6, 0.0);
  // Output times at or before t0 are not scheduled: t0's output (the
  // steady start, always written) is then the only one.
  o.output_times = {o.t0};
  return o;
}

std::vector<std::string> fc_record() {
  // Outer port names of the FuelCellSystem where it exposes them; the 9 states by their parts.
  return {"fc.lambda_O2", "fc.v_st", "fc.P_net", "fc.P_st", "fc.P_cm", "fc.W_cp", "fc.p_sm", "fc.omega_cp",
          "fc.stack.I_st", "fc.shaft.w", "fc.ca.m_O2", "fc.ca.m_N2", "fc.ca.m_w", "fc.an.m_H2", "fc.an.m_w",
          "fc.sm.p", "fc.sm.m", "fc.rm.p"};
}

namespace {

struct FuelCellChoices {
  fuelcell::pukrushpan2004::Choices choices;  // fc.p_sat, fc.eta_cp
};
Fields<FuelCellChoices> choice_settings() {
  return Fields<FuelCellChoices>().nest("fc.", &FuelCellChoices::choices, fuelcell::choice_fields());
}

SystemBuild fuel_cell_bench(std::unique_ptr<Component> model, SolverOptions options) {
  SystemBuild b;
  b.model = std::move(model);
  b.options = std::move(options);
  b.record = fc_record();
  b.roles = {{"lambda_O2", {"fc.lambda_O2"}}, {"hydrogen.current", {"fc.I_st"}}};
  return b;
}

}  // namespace

void register_fuel_cell_systems(SystemRegistry& registry) {
  registry.add("fc-steady",
               "PEM fuel cell system (9 states) at a fixed stack current (load.I_A) and motor voltage (v_cm.k): the "
               "steady point (one row; --set run.t_end_s=10 --set run.output_interval_s=0.25 for a trajectory)",
               choice_settings(), [](const FuelCellChoices& c, const GivenValues&) {
                 return fuel_cell_bench(build_fc_steady(191.0, 164.0, c.choices), fc_steady_options());
               });
  registry.add("fc-step", "fuel cell system: stack current 100 -> 150 -> 191 -> 250 A, v_cm by the feed-forward law (eq. 16)",
               choice_settings(), [](const FuelCellChoices& c, const GivenValues&) {
                 return fuel_cell_bench(build_fc_step(c.choices), fc_options(20.0, 0.25));
               });
}

}  // namespace fchps
