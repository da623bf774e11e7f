// Small circuits: schematics written as connections, registered as the
// systems rc, rlc, rc_pi and supercap-bus.
#include "fchps/components/control/continuous.hpp"
#include "fchps/components/control/math.hpp"
#include "fchps/components/control/profiles.hpp"
#include "fchps/components/control/sampled_pi.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/dcdc_converter.hpp"
#include "fchps/components/electrical/power_load.hpp"
#include "fchps/components/electrical/sensors.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/framework/solver_settings.hpp"
#include "fchps/systems/circuits.hpp"
#include "fchps/systems/library.hpp"

namespace fchps {

using namespace electrical;

// A 10 V source charging 1 mF through 1 kOhm (tau = 1 s).
std::unique_ptr<Component> build_rc_charge() {
  auto rc = std::make_unique<Composite>("rc");
  auto& source = rc->add<ConstantVoltage>("source", 10.0);
  auto& r = rc->add<Resistor>("r", 1e3);
  auto& c = rc->add<Capacitor>("c", 1e-3);
  auto& ground = rc->add<Ground>("ground");
  rc->connect(source.p, r.p);
  rc->connect(r.n, c.p);
  rc->connect(c.n, source.n);
  rc->connect(source.n, ground.p);
  return rc;
}

// A 1 V step at 1 ms into a series R-L-C (R = 1 Ohm, L = 1 mH, C = 100 uF):
// an underdamped response, zeta = 0.158, omega_0 = 3162 rad/s.
std::unique_ptr<Component> build_rlc_step() {
  auto rlc = std::make_unique<Composite>("rlc");
  auto& step = rlc->add<control::Step>("step", 1.0, 1e-3, 0.0, "V");
  auto& source = rlc->add<SignalVoltage>("source");
  auto& r = rlc->add<Resistor>("r", 1.0);
  auto& l = rlc->add<Inductor>("l", 1e-3);
  auto& c = rlc->add<Capacitor>("c", 100e-6);
  auto& ground = rlc->add<Ground>("ground");
  rlc->connect(step.y, source.v);
  rlc->connect(source.p, r.p);
  rlc->connect(r.n, l.p);
  rlc->connect(l.n, c.p);
  rlc->connect(c.n, source.n);
  rlc->connect(source.n, ground.p);
  return rlc;
}

// A sampled PI (Ts = 50 ms) drives a voltage source so that the capacitor
// of an RC circuit (tau = 1 s) follows a 5 V set-point.
std::unique_ptr<Component> build_rc_sampled_pi() {
  auto sys = std::make_unique<Composite>("rc_pi");
  auto& setpoint = sys->add<control::Constant>("setpoint", 5.0);
  auto& pi = sys->add<control::SampledPI>("pi", 0.5, 2.0, 0.05, 0.0, 12.0, "V");
  auto& source = sys->add<SignalVoltage>("source");
  auto& r = sys->add<Resistor>("r", 1e3);
  auto& c = sys->add<Capacitor>("c", 1e-3);
  auto& sensor = sys->add<VoltageSensor>("sensor");
  auto& ground = sys->add<Ground>("ground");
  sys->connect(setpoint.y, pi.reference);
  sys->connect(sensor.v, pi.measurement);
  sys->connect(pi.u, source.v);
  sys->connect(source.p, r.p);
  sys->connect(r.n, c.p);
  sys->connect(c.p, sensor.p);
  sys->connect(c.n, source.n);
  sys->connect(sensor.n, ground.p);
  sys->connect(source.n, ground.p);
  return sys;
}

}  // namespace fchps

namespace fchps {

using namespace electrical;

// Composability check: a constant-power load on a 100 V bus, fed by a
// supercapacitor (20 F at 150 V, 10 mOhm series resistance) through the
// averaged DC/DC converter, whose duty cycle a PI sets to hold the bus
// voltage. An R-C branch damps the L-C bus resonance, which a
// constant-power load would otherwise destabilise (negative incremental
// resistance P / v^2). Energy meters integrate load power and resistive
// losses for the energy balance.
std::unique_ptr<Component> build_supercap_bus() {
  auto sys = std::make_unique<Composite>("supercap_bus");
  // Power path.
  auto& supercap = sys->add<Capacitor>("supercap", 20.0, 150.0);
  auto& esr = sys->add<Resistor>("esr", 0.01);
  auto& esr_sensor = sys->add<CurrentSensor>("esr_sensor");
  auto& converter = sys->add<DCDCConverter>("converter", 1e-3, 0.0);
  auto& bus = sys->add<Capacitor>("bus", 4.7e-3, 100.0);
  auto& damper_r = sys->add<Resistor>("damper_r", 0.5);
  auto& damper_c = sys->add<Capacitor>("damper_c", 20e-3, 100.0);
  auto& damper_sensor = sys->add<CurrentSensor>("damper_sensor");
  auto& load = sys->add<PowerLoad>("load", 50.0);
  auto& ground = sys->add<Ground>("ground");
  sys->connect(supercap.p, esr.p);
  sys->connect(esr.n, esr_sensor.p);
  sys->connect(esr_sensor.n, converter.in_p);
  sys->connect(converter.out_p, bus.p);
  sys->connect(bus.p, damper_sensor.p);
  sys->connect(damper_sensor.n, damper_r.p);
  sys->connect(damper_r.n, damper_c.p);
  sys->connect(bus.p, load.p);
  for (Port* negative : {&supercap.n, &converter.in_n, &converter.out_n, &bus.n, &damper_c.n, &load.n})
    sys->connect(*negative, ground.p);
  // Load demand: 2 kW, 5 kW from 2 s, 1 kW from 6 s.
  auto& demand = sys->add<control::PiecewiseConstant>("demand", std::vector<double>{0.0, 2.0, 6.0},
                                                      std::vector<double>{2000.0, 5000.0, 1000.0}, "W");
  sys->connect(demand.y, load.P);
  // Bus voltage control: D = PI(100 V - v_bus), limited to [0, 1].
  auto& setpoint = sys->add<control::Constant>("setpoint", 100.0);
  auto& bus_sensor = sys->add<VoltageSensor>("bus_sensor");
  auto& pi = sys->add<control::PI>("pi", 0.02, 2.0, 0.0, 1.0, 0.0, 100.0 / 150.0);
  sys->connect(bus.p, bus_sensor.p);
  sys->connect(bus_sensor.n, ground.p);
  sys->connect(setpoint.y, pi.reference);
  sys->connect(bus_sensor.v, pi.measurement);
  sys->connect(pi.u, converter.D);
  // Energy meters (J): load energy and the two resistive losses.
  auto& load_energy = sys->add<control::Integrator>("load_energy", 1.0, 0.0, "J");
  sys->connect(demand.y, load_energy.u);
  auto meter = [&](const std::string& name, RealOutput& current, double ohm) {
    auto& square = sys->add<control::Product>(name + "_i2", "A2");
    auto& power = sys->add<control::Gain>(name + "_power", ohm, "W");
    auto& energy = sys->add<control::Integrator>(name + "_energy", 1.0, 0.0, "J");
    sys->connect(current, square.u1);
    sys->connect(current, square.u2);
    sys->connect(square.y, power.u);
    sys->connect(power.y, energy.u);
  };
  meter("esr_loss", esr_sensor.i, 0.01);
  meter("damper_loss", damper_sensor.i, 0.5);
  return sys;
}

namespace {
struct NoSettings {};
SystemBuild circuit(std::unique_ptr<Component> model, SolverOptions options, std::vector<std::string> record) {
  SystemBuild b;
  b.model = std::move(model);
  b.options = std::move(options);
  b.record = std::move(record);
  return b;
}
}  // namespace

void register_circuits(SystemRegistry& registry) {
  registry.add("rlc", "1 V step at 1 ms into a series RLC circuit (underdamped)", Fields<NoSettings>(),
               [](const NoSettings&, const GivenValues&) {
                 return circuit(build_rlc_step(), solver_options(0.02, 1e-4, 1e-8, 1e-10), {"step.y", "c.v", "l.i", "r.p.v"});
               });
  registry.add("rc", "10 V source charging 1 mF through 1 kOhm", Fields<NoSettings>(),
               [](const NoSettings&, const GivenValues&) {
                 return circuit(build_rc_charge(), solver_options(5.0, 0.05, 1e-8, 1e-10), {"c.v", "r.p.i"});
               });
  registry.add("rc_pi", "sampled PI controller (Ts = 50 ms) regulating an RC circuit to 5 V", Fields<NoSettings>(),
               [](const NoSettings&, const GivenValues&) {
                 return circuit(build_rc_sampled_pi(), solver_options(5.0, 0.05, 1e-8, 1e-10), {"pi.u", "c.v", "r.p.i"});
               });
  registry.add("supercap-bus",
               "constant-power load fed by a supercapacitor through the DC/DC converter, PI on the bus voltage",
               Fields<NoSettings>(), [](const NoSettings&, const GivenValues&) {
                 return circuit(build_supercap_bus(), solver_options(10.0, 0.01, 1e-8, 1e-8),
                                {"bus.v", "supercap.v", "converter.I_conv", "pi.u", "demand.y", "load_energy.y",
                                 "esr_loss_energy.y", "damper_loss_energy.y"});
               });
}

}  // namespace fchps
