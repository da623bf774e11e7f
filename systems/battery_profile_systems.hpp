// Scenario builder for the Smith P2D cell driven by a current profile read
// from a CSV file (components/control/profiles.hpp).
#pragma once

#include <memory>
#include <string>

#include "components/battery/p2d_cell.hpp"
#include "framework/model.hpp"

namespace fchps {

// "cell_profile": the Smith 6 Ah P2D cell `cell` (default 300-state mesh,
// uniform at soc0) driven by the piecewise-constant current of `csv_path`
// ("time_s,current_A" rows, '#' comments and one header line allowed;
// control::PiecewiseConstant::from_csv, breakpoints are time events). The
// profile `profile` drives a SignalCurrent `load` whose p is on cell.p, so a
// positive value is a current leaving the cell at p: it DISCHARGES the cell
// (cell.i = profile value); a negative value charges it; 0 is rest. `ground`
// at cell.n. Before the first breakpoint the first value applies.
std::unique_ptr<Component> build_cell_profile(const std::string& csv_path, double soc0 = 1.0,
                                              battery::P2DMesh mesh = {});

}  // namespace fchps
