// Battery test benches: the Smith P2D cell, packs, strings and the
// single-particle cell under a constant current or a current profile.
// Registered as the systems cell-discharge, paper-pack-discharge,
// series-string, cell-profile and spm-discharge.
#pragma once

#include <memory>
#include <string>

#include "fchps/components/battery/p2d_cell.hpp"
#include "fchps/framework/model.hpp"
#include "fchps/framework/settings.hpp"

namespace fchps {

// "cell-discharge": the Smith 6 Ah P2D cell `cell` (default 300-state mesh)
// discharged at a constant c_rate x 6 A (1C = the 6 Ah nominal capacity) from
// a uniform state at soc0, by a ConstantCurrent `load` whose p is wired to
// cell.p (so the current leaves the cell at p: p.i = -I), `ground` at cell.n.
// c_rate = 0 gives open circuit; c_rate < 0 charges.
std::unique_ptr<Component> build_cell_discharge(double c_rate = 1.0, double soc0 = 1.0, battery::P2DMesh mesh = {});

// A ScaledPack `pack` (one P2DCell `pack.cell` standing for n_series x
// n_parallel Smith cells, scaler `pack.scale`) discharged at a constant
// c_rate x n_parallel x 6 A by a ConstantCurrent `load` (p on pack.p),
// `ground` at pack.n. Pack voltage: pack.v; cell: pack.cell.v.
std::unique_ptr<Component> build_pack_discharge(int n_series = 28, int n_parallel = 1, double c_rate = 1.0,
                                                double soc0 = 1.0, battery::P2DMesh mesh = {});

// "series-string": K individually modelled Smith P2D cells `string.cell0 ..
// string.cell{K-1}` in series, discharged at c_rate x 6 A by `load`, with a
// reproducible per-cell spread (battery::spread_cells: area, D_s_n, R_f x
// (1 + rel_spread z)); rel_spread = 0 gives identical cells.
std::unique_ptr<Component> build_series_string(int K = 4, double c_rate = 1.0, double soc0 = 1.0,
                                               double rel_spread = 0.0, battery::P2DMesh mesh = {},
                                               unsigned seed = 1);

// "paper-pack-discharge": the paper's pack (battery::paper_pack(): 28 s x 1 p
// Smith cells, 10 Ah plate area) as a ScaledPack `pack`, discharged at
// c_rate x 10 A from soc0 (default 0.8, the LQ operating point).
std::unique_ptr<Component> build_paper_pack_discharge(double c_rate = 1.0, double soc0 = 0.8,
                                                      battery::P2DMesh mesh = {});

// "spm-discharge": the 4-node single-particle cell `cell` (battery::SpmCell<4>)
// at c_rate x 6 A, wired as build_cell_discharge.
std::unique_ptr<Component> build_spm_discharge(double c_rate = 1.0, double soc0 = 1.0);

// "cell-profile": the Smith 6 Ah P2D cell `cell` (uniform at soc0) driven by
// the piecewise-constant current of `csv_path` ("time_s,current_A" rows, '#'
// comments and one header line allowed; control::read_profile_csv,
// breakpoints are time events). The profile `profile` drives a SignalCurrent
// `load` whose p is on cell.p, so a positive value is a current leaving the
// cell at p: it DISCHARGES the cell (cell.i = profile value); a negative
// value charges it; 0 is rest. `ground` at cell.n.
std::unique_ptr<Component> build_cell_profile(const std::string& csv_path, double soc0 = 1.0,
                                              battery::P2DMesh mesh = {});

// Refuses (SettingError naming the key, its value, where it was given and
// the start voltage) a model with a P2D cell whose cut-offs do not bracket
// its start voltage, the open-circuit voltage at soc0: a discharge's v_min at
// or above it (or a v_max at or below it) is never crossed, since a root
// fires on a change of sign, and the run would integrate far past every
// physical limit. Registered as a start check of every system with P2D cells.
void check_cell_cut_offs(const Component& model, const GivenValues& given);

}  // namespace fchps
