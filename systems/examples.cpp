// Small example systems: schematics written as connections.
#include "components/control/sampled_pi.hpp"
#include "components/control/sources.hpp"
#include "components/electrical/basic.hpp"
#include "components/electrical/sensors.hpp"
#include "components/electrical/sources.hpp"
#include "systems/scenarios.hpp"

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
  auto& step = rlc->add<control::Step>("step", 1.0, 1e-3);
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
  auto& pi = sys->add<control::SampledPI>("pi", 0.5, 2.0, 0.05, 0.0, 12.0);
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
