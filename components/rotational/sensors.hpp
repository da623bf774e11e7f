// Ideal rotational sensors: read a shaft quantity onto a signal output.
#pragma once

#include "fchps/components/rotational/flange.hpp"

namespace fchps::rotational {

// w = the flange's speed [rad/s]; takes no torque (a shaft speed as a named
// output, e.g. the compressor's omega_cp).
class SpeedSensor : public Atomic<SpeedSensor> {
 public:
  explicit SpeedSensor(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "rotational.SpeedSensor"; }
  Flange flange{*this, "flange"};
  RealOutput w{*this, "w", {.unit = "rad/s", .nominal = 100.0}};
  template <class T> void equations(Local<T>& e) const {
    e[no_torque] = e(flange.tau);
    e[reading] = e(w.y) - e(flange.w);
  }

 private:
  Eq no_torque = equation("no_torque"), reading = equation("reading");
};

}  // namespace fchps::rotational
