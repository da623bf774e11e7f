// The SUNDIALS verification problems as component types (components/library.hpp).
#include "fchps/components/library.hpp"
#include "fchps/components/reference/heat2d.hpp"
#include "fchps/components/reference/robertson.hpp"

namespace fchps::reference {

namespace {
struct Heat2DArgs {
  int m = 10;
};
}  // namespace

void register_types(ComponentRegistry& r) {
  r.add("reference.Robertson", "Robertson's stiff kinetics DAE (SUNDIALS idaRoberts)", make_as<Robertson>());
  Fields<Heat2DArgs> heat;
  heat.integer("m", &Heat2DArgs::m, 3, 2000, "grid points per side");
  r.add("reference.Heat2D", "2-D heat equation on an m x m grid (SUNDIALS idaHeat2D)", heat,
        [](const std::string& name, const Heat2DArgs& a) { return std::make_unique<Heat2D>(name, a.m); });
}

}  // namespace fchps::reference
