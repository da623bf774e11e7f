// Scenario builder for the P2D cell under a CSV current profile.
#include "systems/battery_profile_systems.hpp"

#include "components/battery/p2d_cell.hpp"
#include "components/control/profiles.hpp"
#include "components/electrical/basic.hpp"
#include "components/electrical/sources.hpp"

namespace fchps {

std::unique_ptr<Component> build_cell_profile(const std::string& csv_path, double soc0, battery::P2DMesh mesh) {
  using namespace electrical;
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("cell_profile");
  auto& cell = sys->add<battery::P2DCell>("cell", params, mesh, soc0);
  // The reader of PiecewiseConstant::from_csv (which returns an unowned
  // component; Composite::add constructs in place).
  auto [times, values] = control::read_profile_csv(csv_path);
  auto& profile = sys->add<control::PiecewiseConstant>("profile", std::move(times), std::move(values));
  // SignalCurrent drives its input from its p through itself to its n: with
  // its p on cell.p a positive profile value leaves the cell at p, i.e.
  // discharges it (as ConstantCurrent in build_cell_discharge).
  auto& load = sys->add<SignalCurrent>("load");
  auto& ground = sys->add<Ground>("ground");
  sys->connect(profile.y, load.i);
  sys->connect(load.p, cell.p);
  sys->connect(load.n, cell.n);
  sys->connect(cell.n, ground.p);
  return sys;
}

}  // namespace fchps
