#include "fchps/systems/fchps.hpp"

#include "fchps/components/battery/pack.hpp"
#include "fchps/components/control/profiles.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/dcdc_converter.hpp"
#include "fchps/components/electrical/power_load.hpp"
#include "fchps/components/electrical/sensors.hpp"
#include "fchps/systems/battery_systems.hpp"
#include "fchps/systems/figures.hpp"

namespace fchps {

const Fields<FchpsConfig>& fchps_fields() {
  static const Fields<FchpsConfig> fields = [] {
    using C = FchpsConfig;
    Fields<C> f;
    f.nest("load.", &C::load, load_fields())
        .real("battery.cell.soc0", &C::soc0, "1", Range{0, 1, true, true}, "the battery's initial SOC")
        .nest("battery.", &C::mesh, battery::mesh_fields())
        .real("converter.L_H", &C::inductance_H, "H", Range::above(0, 1e3),
              "averaged-model inductance of the converter (and of the controller's model)")
        .nest("power_ctrl.", &C::power_ctrl, hybrid::power_split_fields())
        .nest("ekf.", &C::ekf, battery::soc_filter_fields())
        .nest("noise.", &C::noise, noise_fields())
        .nest("model_error.", &C::model_error, battery::model_error_fields())
        .real("metric.cost_from_s", &C::cost_from_s, "s", Range::closed(-1e9, 1e9),
              "the lambda_O2 cost integral counts from here");
    return f;
  }();
  return fields;
}

namespace {

// The settings the LQ split's first design reads, with their values: what a
// failed design (no gain at the first operating point) depends on.
std::string design_settings(const FchpsConfig& c, const GivenValues* given) {
  const GivenValues none;
  std::string out;
  for (const SettingRow& row : fchps_fields().rows(c, given ? *given : none)) {
    const std::string& key = row.spec.key;
    const bool read = key == "converter.L_H" || key == "battery.cell.soc0" || key == "load.power_W" ||
                      key.rfind("power_ctrl.", 0) == 0 || (key.rfind("model_error.", 0) == 0 && row.value != "0");
    if (!read) continue;
    const std::string at = row.origin == "default" ? "" : " (" + row.origin + ")";
    if (key == "load.power_W") {  // the first load is the design point
      out += std::string(out.empty() ? "" : ", ") + "load.power_W[0] = " + number_text(c.load.power_W.front()) + " W" + at;
      continue;
    }
    out += (out.empty() ? "" : ", ") + key + " = " + row.value + (row.spec.unit == "1" ? "" : " " + row.spec.unit) + at;
  }
  return out;
}

}  // namespace

std::unique_ptr<Component> build_fchps(const FchpsConfig& c, const GivenValues* given) {
  const battery::PackParams pack = battery::paper_pack();
  const double P0 = c.load.power_W.front();
  auto sys = std::make_unique<Composite>("fchps");

  // ---- plant (Fig. 1)
  auto& fc = sys->add<fuelcell::FuelCellSystem>("fc");
  // Start guesses near the steady state: the converter carries the first load.
  auto& converter = sys->add<electrical::DCDCConverter>("converter", c.inductance_H, P0 / pack.ocv(c.soc0));
  auto& battery = sys->add<battery::ScaledPack>("battery", pack.n_series, pack.n_parallel, pack.cell, c.mesh, c.soc0);
  auto& load = sys->add<electrical::PowerLoad>("load", 1.0, pack.ocv(c.soc0));
  auto& demand = sys->add<control::PiecewiseConstant>("demand", c.load.time_s, c.load.power_W, "W");
  auto& ground = sys->add<electrical::Ground>("ground");
  auto& conv_current = sys->add<electrical::CurrentSensor>("conv_current");     // I_conv into the bus
  auto& batt_current = sys->add<electrical::CurrentSensor>("battery_current");  // discharge current
  auto& bus_voltage = sys->add<electrical::VoltageSensor>("bus_voltage");       // v_batt

  sys->connect(fc.p(), converter.in_p);
  sys->connect(fc.n(), converter.in_n);
  sys->connect(converter.out_p, conv_current.p);
  sys->connect(battery.p, batt_current.p);
  sys->connect(conv_current.n, batt_current.n);  // the bus node
  sys->connect(load.p, batt_current.n);
  sys->connect(bus_voltage.p, batt_current.n);
  for (Port* negative : std::initializer_list<Port*>{&fc.n(), &converter.out_n, &battery.n, &load.n, &bus_voltage.n})
    sys->connect(*negative, ground.p);
  sys->connect(demand.y, load.P);

  add_air_flow_control(*sys, fc, c.noise);

  // ---- SOC estimation (§1.2)
  Port& i_measured = measured(*sys, batt_current.i, "current_noise", c.noise.current_A, c.noise, 2);
  Port& v_measured = measured(*sys, bus_voltage.v, "voltage_noise", c.noise.voltage_V, c.noise, 3);
  auto& ekf = sys->add<battery::PaperSocObserver>("ekf", battery::PaperFilter{pack, c.soc0, c.ekf, c.model_error});
  sys->connect(i_measured, *ekf.i);
  sys->connect(v_measured, *ekf.v);

  // ---- LQ power split (§2.2): first designed at the first load and a typical stack voltage.
  hybrid::PowerSplitController* designed = nullptr;
  try {
    designed = &sys->add<hybrid::PowerSplitController>(
        "power_ctrl", hybrid::paper_pack_split_model(c.soc0, c.model_error, c.inductance_H), c.power_ctrl,
        std::vector<double>{P0, 250.0});
  } catch (const ModelError& e) {
    throw ModelError(std::string(e.what()) + "; the design reads " + design_settings(c, given));
  }
  auto& power_ctrl = *designed;
  sys->connect(measured(*sys, conv_current.i, "I_conv_noise", c.noise.current_A, c.noise, 4), power_ctrl.x(0));
  sys->connect(*ekf.soc, power_ctrl.x(1));
  sys->connect(demand.y, power_ctrl.s(0));
  sys->connect(fc.port("v_st"), power_ctrl.s(1));
  sys->connect(power_ctrl.u(0), converter.D);

  add_lambda_cost(*sys, fc);
  return sys;
}

SystemBuild fchps_system(const FchpsConfig& c, const GivenValues* given) {
  SystemBuild b;
  b.model = build_fchps(c, given);
  const GivenValues none;
  b.options = fuel_cell_start(c.load.power_W.front(), {"converter.I_conv", "air_ctrl.I"}, given ? *given : none,
                              "load.power_W");
  b.options.t_end = 500.0;
  b.options.output_interval = 0.5;
  b.options.rtol = 1e-6;
  b.options.atol = 1e-8;
  // After each of the LQ split's restarts the step doubles about ten times,
  // and IDA asks for a Jacobian at every doubling: formed from the kept one
  // and its mass part, sim1 takes 15 % fewer instructions, step-20-35 and
  // step-30-35 12-14 % (bench/results/profile.md), its figures within 2e-6.
  b.options.jacobian_reuse_steps = 20;
  b.record = {"fc.P_st", "fc.lambda_O2", "fc.I_st", "fc.W_cp", "air_ctrl.W_cp_ref", "fc.v_st", "fc.v_cm", "fc.P_cm",
              "ekf.soc", "converter.I_conv", "converter.D", "lambda_cost.y", "fc.p_sm",
              // powers, the pack as a whole, the cell's observables
              "load.P", "battery.v", "battery.i", "battery.P", "converter.P_out", "battery.soc",
              "battery.soc_solid_min", "battery.soc_solid_max", "battery.cell.P", "battery.cell.theta_se_n_min",
              "battery.cell.theta_se_n_max", "battery.cell.theta_se_p_min", "battery.cell.theta_se_p_max",
              "battery.cell.c_e_min", "battery.cell.c_e_max", "battery.cell.n_Li_solid",
              "battery.cell.n_Li_electrolyte"};
  b.roles = {{"bus.in.converter", {"converter.P_out"}}, {"bus.in.battery", {"battery.P"}}, {"bus.out.load", {"load.P"}}};
  add_fuel_cell_roles(b.roles, "demand", c.cost_from_s);
  b.roles.insert(b.roles.end(), {{"energy.out.load", {"load.P"}},
                                 {"energy.in.stack", {"fc.P_st"}},
                                 {"energy.in.battery", {"battery.P"}},
                                 {"energy.stored.inductor", {"converter.E_L"}},
                                 {"soc", {"battery.soc"}},
                                 {"soc.estimate", {"ekf.soc"}},
                                 {"counter.riccati_solves", {"power_ctrl.solves"}},
                                 {"counter.riccati_failures", {"power_ctrl.failed_solves"}},
                                 {"counter.ekf_updates", {"ekf.filter.updates"}}});
  add_role_figures(b);
  b.start_checks.push_back(check_cell_cut_offs);
  return b;
}

void register_fchps(SystemRegistry& registry) {
  registry.add("fchps",
               "the paper's fuel cell hybrid power system: 9-state PEM fuel cell, averaged DC/DC converter, 28-cell P2D "
               "pack (310 plant states), air-flow PI, LQ power split, EKF",
               fchps_fields(), [](const FchpsConfig& c, const GivenValues& given) { return fchps_system(c, &given); });
}

}  // namespace fchps
