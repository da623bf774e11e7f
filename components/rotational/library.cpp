// The rotational domain's component types (components/library.hpp).
#include "fchps/components/library.hpp"
#include "fchps/components/rotational/basic.hpp"
#include "fchps/components/rotational/dc_motor.hpp"
#include "fchps/components/rotational/sensors.hpp"

namespace fchps::rotational {

void register_types(ComponentRegistry& r) {
  r.add("rotational.Inertia", "rotating inertia J dw/dt = sum of torques (flange)", make_as<Inertia>(1.0), {"J"});
  r.add("rotational.Fixed", "a flange held at rest (the reference of a shaft)", make_as<Fixed>());
  r.add("rotational.TorqueSource", "torque on the flange from the signal input tau", make_as<TorqueSource>());
  r.add("rotational.Damper", "viscous damper tau = d (w_a - w_b)", make_as<Damper>(0.0), {"d"});
  r.add("rotational.DCMotor", "permanent-magnet DC motor: pins p, n, flange; L_a = 0 makes the current algebraic",
        make_as<DCMotor>(1.0, 1.0, 1.0), {"k_t", "k_v", "R_a"})
      .examples = {{{"L_a_H", "1e-3"}}};
  r.add("rotational.SpeedSensor", "signal w = the flange's speed", make_as<SpeedSensor>());
}

}  // namespace fchps::rotational
