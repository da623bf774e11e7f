#include "fchps/systems/library.hpp"

namespace fchps {

const SystemRegistry& system_library() {
  static const SystemRegistry library = [] {
    SystemRegistry r;
    register_circuits(r);
    register_reference_systems(r);
    register_fuel_cell_systems(r);
    register_battery_systems(r);
    register_fchps(r);
    register_fc_supercap(r);
    return r;
  }();
  return library;
}

}  // namespace fchps
