// The component library as a registry: every type a model file, Python or
// the generic tests can name ("electrical.Resistor"). Each domain registers
// its own types in its own library.cpp, so an edit rebuilds that domain only;
// a new component is one line there.
#pragma once

#include "fchps/framework/registry.hpp"

namespace fchps {

const ComponentRegistry& component_library();

namespace electrical { void register_types(ComponentRegistry& r); }
namespace rotational { void register_types(ComponentRegistry& r); }
namespace control { void register_types(ComponentRegistry& r); }
namespace battery { void register_types(ComponentRegistry& r); }
namespace hybrid { void register_types(ComponentRegistry& r); }
namespace gas { void register_types(ComponentRegistry& r); }
namespace fuelcell { void register_types(ComponentRegistry& r); }
namespace reference { void register_types(ComponentRegistry& r); }

}  // namespace fchps
