// Scenario builders for battery packs (components/battery/pack.hpp) and the
// single-particle cell (components/battery/spm.hpp).
#pragma once

#include <memory>

#include "components/battery/p2d_cell.hpp"
#include "framework/model.hpp"

namespace fchps {

// "pack_discharge": a ScaledPack `pack` (one P2DCell `pack.cell` standing for
// n_series x n_parallel Smith cells, scaler `pack.scale`) discharged at a
// constant c_rate x n_parallel x 6 A by a ConstantCurrent `load` (p on
// pack.p), `ground` at pack.n. Pack voltage: pack.scale.v; cell: pack.cell.v.
std::unique_ptr<Component> build_pack_discharge(int n_series = 28, int n_parallel = 1, double c_rate = 1.0,
                                                double soc0 = 1.0, battery::P2DMesh mesh = {});

// "series_string": K individually modelled Smith P2D cells `string.cell0 ..
// string.cell{K-1}` in series, discharged at c_rate x 6 A by `load`, with a
// reproducible per-cell spread (battery::spread_cells: area, D_s_n, R_f x
// (1 + rel_spread z)); rel_spread = 0 gives identical cells.
std::unique_ptr<Component> build_series_string(int K = 4, double c_rate = 1.0, double soc0 = 1.0,
                                               double rel_spread = 0.0, battery::P2DMesh mesh = {},
                                               unsigned seed = 1);

// "paper_pack_discharge": the paper's pack (battery::paper_pack(): 28 s x 1 p
// Smith cells, 10 Ah plate area) as a ScaledPack `pack`, discharged at
// c_rate x 10 A from soc0 (default 0.8, the LQ operating point).
std::unique_ptr<Component> build_paper_pack_discharge(double c_rate = 1.0, double soc0 = 0.8,
                                                      battery::P2DMesh mesh = {});

// "spm_discharge": the 4-node single-particle cell `cell` (battery::SpmCell<4>)
// at c_rate x 6 A, wired as build_cell_discharge.
std::unique_ptr<Component> build_spm_discharge(double c_rate = 1.0, double soc0 = 1.0);

}  // namespace fchps
