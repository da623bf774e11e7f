// Every atomic component type with a default instance, so that generic
// tests (AD Jacobian against finite differences, balance, naming) run over
// the whole library. Add each new component type here.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "framework/model.hpp"

namespace fchps {

struct CatalogEntry {
  std::string type;
  std::function<std::unique_ptr<AtomicComponent>()> make;
};
const std::vector<CatalogEntry>& component_catalog();

}  // namespace fchps
