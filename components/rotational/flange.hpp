// The rotational connector: angular speed w (across, rad/s) and torque tau
// (through, N m, positive into the component). Speeds are absolute (an
// inertial frame), so a network needs no reference component.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::rotational {

inline const PortType& flange_type() {
  static const PortType type{"rotational",
                             {{"w", PortVarKind::Across, "rad/s", 100.0}, {"tau", PortVarKind::Through, "N.m", 1.0}},
                             /*needs_reference=*/false,
                             ""};
  return type;
}

class Flange : public Port {
 public:
  Flange(Component& owner, std::string name) : Port(owner, std::move(name), flange_type()), w(var(0)), tau(var(1)) {}
  Var w, tau;
};

}  // namespace fchps::rotational
