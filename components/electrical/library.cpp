// The electrical domain's component types (components/library.hpp).
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/cycler.hpp"
#include "fchps/components/electrical/dcdc_converter.hpp"
#include "fchps/components/electrical/diode.hpp"
#include "fchps/components/electrical/power_load.hpp"
#include "fchps/components/electrical/sensors.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/components/library.hpp"

namespace fchps::electrical {

namespace {
struct CyclerArgs {
  CyclerAfterLimit after = CyclerAfterLimit::Stop;
};
}  // namespace

void register_types(ComponentRegistry& r) {
  r.add("electrical.Ground", "zero potential, the reference of a network (pin p)", make_as<Ground>());
  r.add("electrical.Resistor", "linear resistor v = R i (pins p, n)", make_as<Resistor>(1.0), {"R"});
  r.add("electrical.Capacitor", "capacitor C dv/dt = i (pins p, n; v_start)", make_as<Capacitor>(1.0), {"C"});
  r.add("electrical.Inductor", "inductor L di/dt = v (pins p, n; i_start)", make_as<Inductor>(1.0), {"L"});
  r.add("electrical.Diode", "Shockley diode (pins p, n)", make_as<Diode>());
  r.add("electrical.ConstantVoltage", "ideal voltage source p.v - n.v = V", make_as<ConstantVoltage>(0.0), {"V"});
  r.add("electrical.SignalVoltage", "voltage source p.v - n.v = v, v a signal input", make_as<SignalVoltage>());
  r.add("electrical.ConstantCurrent", "ideal current source: I from p through the source to n",
        make_as<ConstantCurrent>(0.0), {"I"});
  r.add("electrical.SignalCurrent", "current source driven by the signal input i", make_as<SignalCurrent>());
  r.add("electrical.PowerLoad", "constant-power load i = P / v, P [W] a signal input (pins p, n)", make_as<PowerLoad>());
  r.add("electrical.DCDCConverter",
        "averaged DC/DC converter (Di Domenico et al. 2010, eqs. 13-14): pins in_p, in_n, out_p, out_n, duty cycle D",
        make_as<DCDCConverter>(1.0), {"L"});
  r.add("electrical.VoltageSensor", "signal v = p.v - n.v, no current", make_as<VoltageSensor>());
  r.add("electrical.CurrentSensor", "signal i = current from p to n, no voltage drop", make_as<CurrentSensor>());
  Fields<CyclerArgs> cycler;
  cycler.choice("after", &CyclerArgs::after, {"stop", "constant-voltage", "rest"},
                "what follows the constant-current step at v_limit");
  r.add("electrical.Cycler", "battery cycler channel: constant current to v_limit, then stop, CV or rest", cycler,
        [](const std::string& name, const CyclerArgs& a) { return std::make_unique<Cycler>(name, 1.0, 1.0, a.after); },
        {"I_set", "v_limit"})
      .examples = {{{"after", "constant-voltage"}, {"i_end_A", "0.3"}}};
}

}  // namespace fchps::electrical
