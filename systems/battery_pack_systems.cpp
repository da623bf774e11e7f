// Scenario builders for battery packs and the single-particle cell.
#include "systems/battery_pack_systems.hpp"

#include "components/battery/pack.hpp"
#include "components/battery/spm.hpp"
#include "components/electrical/basic.hpp"
#include "components/electrical/sources.hpp"

namespace fchps {

namespace {
// ConstantCurrent drives I from its p through itself to its n: with its p
// on the battery's p the current leaves the battery at p (discharge).
void load_and_ground(Composite& sys, Port& p, Port& n, double ampere) {
  auto& load = sys.add<electrical::ConstantCurrent>("load", ampere);
  auto& ground = sys.add<electrical::Ground>("ground");
  sys.connect(load.p, p);
  sys.connect(load.n, n);
  sys.connect(n, ground.p);
}
}  // namespace

std::unique_ptr<Component> build_pack_discharge(int n_series, int n_parallel, double c_rate, double soc0,
                                                battery::P2DMesh mesh) {
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("pack_discharge");
  auto& pack = sys->add<battery::ScaledPack>("pack", n_series, n_parallel, params, mesh, soc0);
  load_and_ground(*sys, pack.p, pack.n, c_rate * n_parallel * params.nominal_capacity_Ah);
  return sys;
}

std::unique_ptr<Component> build_series_string(int K, double c_rate, double soc0, double rel_spread,
                                               battery::P2DMesh mesh, unsigned seed) {
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("series_string");
  auto& string = sys->add<battery::SeriesString>("string", battery::spread_cells(params, K, rel_spread, seed), mesh, soc0);
  load_and_ground(*sys, string.p(), string.n(), c_rate * params.nominal_capacity_Ah);
  return sys;
}

std::unique_ptr<Component> build_paper_pack_discharge(double c_rate, double soc0, battery::P2DMesh mesh) {
  const battery::PackParams pk = battery::paper_pack();
  auto sys = std::make_unique<Composite>("paper_pack_discharge");
  auto& pack = sys->add<battery::ScaledPack>("pack", pk.n_series, pk.n_parallel, pk.cell, mesh, soc0);
  load_and_ground(*sys, pack.p, pack.n, c_rate * pk.capacity_Ah());
  return sys;
}

std::unique_ptr<Component> build_spm_discharge(double c_rate, double soc0) {
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("spm_discharge");
  auto& cell = sys->add<battery::SpmCell<4>>("cell", params, soc0);
  load_and_ground(*sys, cell.p, cell.n, c_rate * params.nominal_capacity_Ah);
  return sys;
}

}  // namespace fchps
