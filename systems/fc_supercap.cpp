// A second topology from the same parts: the fuel cell system and the
// averaged DC/DC converter feed a bus buffered by an ultracapacitor bank
// (supercap + esr) instead of the battery; a cascade of PIs (bank voltage ->
// converter current -> duty cycle) lets the fuel cell follow the mean load
// while the bank takes the steps. Registered as the system "fc-supercap".
#include "fchps/components/control/continuous.hpp"
#include "fchps/components/control/profiles.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/dcdc_converter.hpp"
#include "fchps/components/electrical/power_load.hpp"
#include "fchps/components/electrical/sensors.hpp"
#include "fchps/systems/figures.hpp"
#include "fchps/systems/hybrid_parts.hpp"
#include "fchps/systems/library.hpp"

namespace fchps {

namespace {

struct SupercapConfig {
  LoadProfile load;
  MeasurementNoise noise;
  double v_ref_V = 105.0;  // the bank's voltage set-point (and its start)
  double cost_from_s = 0.0;
};

const Fields<SupercapConfig>& supercap_fields() {
  static const Fields<SupercapConfig> fields = [] {
    using C = SupercapConfig;
    Fields<C> f;
    f.nest("load.", &C::load, load_fields())
        .nest("noise.", &C::noise, noise_fields())
        // From 1 V: the first load over a 1e-308 V bus put an infinite current into the converter's start.
        .real("supercap.v_ref_V", &C::v_ref_V, "V", Range::closed(1, 1e4),
              "the bank's voltage set-point and start voltage")
        .real("metric.cost_from_s", &C::cost_from_s, "s", Range::closed(-1e9, 1e9),
              "the lambda_O2 cost integral counts from here");
    return f;
  }();
  return fields;
}

std::unique_ptr<Component> build_fc_supercap(const SupercapConfig& c) {
  const double P0 = c.load.power_W.front(), v_ref = c.v_ref_V;
  auto sys = std::make_unique<Composite>("fc_supercap");
  auto& fc = sys->add<fuelcell::FuelCellSystem>("fc");
  auto& converter = sys->add<electrical::DCDCConverter>("converter", 1.0, P0 / v_ref);
  auto& bank = sys->add<electrical::Capacitor>("supercap", 30.0, v_ref);
  auto& esr = sys->add<electrical::Resistor>("esr", 0.01);
  auto& load = sys->add<electrical::PowerLoad>("load", 1.0, v_ref);
  auto& demand = sys->add<control::PiecewiseConstant>("demand", c.load.time_s, c.load.power_W, "W");
  auto& ground = sys->add<electrical::Ground>("ground");
  auto& conv_current = sys->add<electrical::CurrentSensor>("conv_current");
  auto& bank_current = sys->add<electrical::CurrentSensor>("supercap_current");  // discharge current
  auto& bus_voltage = sys->add<electrical::VoltageSensor>("bus_voltage");
  sys->connect(fc.p(), converter.in_p);
  sys->connect(fc.n(), converter.in_n);
  sys->connect(converter.out_p, conv_current.p);
  sys->connect(bank.p, esr.p);
  sys->connect(esr.n, bank_current.p);
  sys->connect(conv_current.n, bank_current.n);  // the bus node
  sys->connect(load.p, bank_current.n);
  sys->connect(bus_voltage.p, bank_current.n);
  for (Port* negative : std::initializer_list<Port*>{&fc.n(), &converter.out_n, &bank.n, &load.n, &bus_voltage.n})
    sys->connect(*negative, ground.p);
  sys->connect(demand.y, load.P);
  add_air_flow_control(*sys, fc, c.noise);
  // Power split by cascade: the bank voltage PI asks for a converter current
  // (the fuel cell follows the mean load, the bank buffers the steps), the
  // current PI sets the duty cycle. Gains: outer loop ~0.2 rad/s with 30 F,
  // inner ~1 rad/s with 1 H at 250 V. Integral parts start near the steady
  // state (the bank idle, the stack carrying the first load).
  auto& setpoint = sys->add<control::Constant>("v_ref", v_ref);
  auto& voltage_ctrl = sys->add<control::PI>("voltage_ctrl", 6.0, 0.3, 0.0, 600.0, 0.0, P0 / v_ref);
  auto& current_ctrl = sys->add<control::PI>("current_ctrl", 0.004, 0.01, 0.05, 0.95, 0.0, v_ref / 250.0);
  sys->connect(setpoint.y, voltage_ctrl.reference);
  sys->connect(bus_voltage.v, voltage_ctrl.measurement);
  sys->connect(voltage_ctrl.u, current_ctrl.reference);
  sys->connect(conv_current.i, current_ctrl.measurement);
  sys->connect(current_ctrl.u, converter.D);
  add_lambda_cost(*sys, fc);
  return sys;
}

SystemBuild fc_supercap_system(const SupercapConfig& c, const GivenValues& given) {
  SystemBuild b;
  b.model = build_fc_supercap(c);
  b.options = fuel_cell_start(c.load.power_W.front(),
                              {"converter.I_conv", "air_ctrl.I", "voltage_ctrl.I", "current_ctrl.I"}, given,
                              "load.power_W");
  b.options.t_end = 120.0;
  b.options.output_interval = 0.1;
  b.record = {"fc.P_st", "fc.lambda_O2", "fc.I_st", "fc.W_cp", "air_ctrl.W_cp_ref", "fc.v_st", "fc.v_cm",
              "converter.I_conv", "converter.D", "supercap.v", "bus_voltage.v", "voltage_ctrl.u", "lambda_cost.y",
              "load.P", "converter.P_out"};
  // The bank's power at the bus: bus voltage times the bank's discharge current.
  b.derived = [](const Assembly& a) {
    const int v = a.find("bus_voltage.v"), i = a.find("supercap_current.i");
    return std::vector<Recorder::Derived>{{"supercap.P", "W", [v, i](const double* y) { return y[v] * y[i]; }}};
  };
  b.roles = {{"bus.in.converter", {"converter.P_out"}}, {"bus.in.supercap", {"supercap.P"}}, {"bus.out.load", {"load.P"}}};
  add_fuel_cell_roles(b.roles, "demand", c.cost_from_s);
  b.roles.push_back({"final.supercap_v_final_V", {"supercap.v"}});
  add_role_figures(b);
  return b;
}

}  // namespace

void register_fc_supercap(SystemRegistry& registry) {
  registry.add("fc-supercap",
               "second topology: fuel cell + DC/DC + ultracapacitor bank (supercap, esr), PI cascade power split",
               supercap_fields(), [](const SupercapConfig& c, const GivenValues& given) { return fc_supercap_system(c, given); });
}

}  // namespace fchps
