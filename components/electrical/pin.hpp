// The electrical connector: potential v (across) and current i (through,
// positive into the component), as the Modelica Standard Library's Pin.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::electrical {

inline const PortType& pin_type() {
  static const PortType type{"electrical",
                             {{"v", PortVarKind::Across, "V", 1.0}, {"i", PortVarKind::Through, "A", 1.0}},
                             /*needs_reference=*/true,
                             "add a Ground connected to it"};
  return type;
}

class Pin : public Port {
 public:
  Pin(Component& owner, std::string name) : Port(owner, std::move(name), pin_type()), v(var(0)), i(var(1)) {}
  Var v, i;
};

}  // namespace fchps::electrical
