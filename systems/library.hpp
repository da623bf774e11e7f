// The built-in systems as a registry (framework/registry.hpp): each system
// file registers its schematics with one function, called here.
#pragma once

#include "fchps/framework/registry.hpp"

namespace fchps {

const SystemRegistry& system_library();

void register_fchps(SystemRegistry& registry);
void register_fc_supercap(SystemRegistry& registry);
void register_circuits(SystemRegistry& registry);
void register_battery_systems(SystemRegistry& registry);
void register_fuel_cell_systems(SystemRegistry& registry);
void register_reference_systems(SystemRegistry& registry);

}  // namespace fchps
