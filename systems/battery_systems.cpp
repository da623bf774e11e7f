// Scenario builders for the lithium-ion P2D cell.
#include "systems/battery_systems.hpp"

#include "components/battery/p2d_cell.hpp"
#include "components/electrical/basic.hpp"
#include "components/electrical/sources.hpp"

namespace fchps {

std::unique_ptr<Component> build_cell_discharge(double c_rate, double soc0, battery::P2DMesh mesh) {
  using namespace electrical;
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("cell_discharge");
  auto& cell = sys->add<battery::P2DCell>("cell", params, mesh, soc0);
  // ConstantCurrent drives I from its p through itself to its n: with its p
  // on cell.p the current flows out of the cell's positive terminal.
  auto& load = sys->add<ConstantCurrent>("load", c_rate * params.nominal_capacity_Ah);
  auto& ground = sys->add<Ground>("ground");
  sys->connect(load.p, cell.p);
  sys->connect(load.n, cell.n);
  sys->connect(cell.n, ground.p);
  return sys;
}

}  // namespace fchps
