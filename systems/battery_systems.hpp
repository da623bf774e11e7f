// Scenario builders for the lithium-ion P2D cell (components/battery).
#pragma once

#include <memory>

#include "components/battery/p2d_cell.hpp"
#include "framework/model.hpp"

namespace fchps {

// "cell_discharge": the Smith 6 Ah P2D cell `cell` (default 300-state mesh)
// discharged at a constant c_rate x 6 A (1C = the 6 Ah nominal capacity) from
// a uniform state at soc0, by a ConstantCurrent `load` whose p is wired to
// cell.p (so the current leaves the cell at p: p.i = -I), `ground` at cell.n.
// c_rate = 0 gives open circuit; c_rate < 0 charges.
std::unique_ptr<Component> build_cell_discharge(double c_rate = 1.0, double soc0 = 1.0,
                                                battery::P2DMesh mesh = {});

}  // namespace fchps
