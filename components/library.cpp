#include "fchps/components/library.hpp"

namespace fchps {

const ComponentRegistry& component_library() {
  static const ComponentRegistry library = [] {
    ComponentRegistry r;
    electrical::register_types(r);
    rotational::register_types(r);
    control::register_types(r);
    battery::register_types(r);
    hybrid::register_types(r);
    gas::register_types(r);
    fuelcell::register_types(r);
    reference::register_types(r);
    return r;
  }();
  return library;
}

}  // namespace fchps
