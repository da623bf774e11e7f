// The battery parts' structural arguments as settings: the named cell
// parameter sets, the P2D mesh, packs and strings. Declared once here, read
// by the component registry (library.cpp) and by the systems that build
// these parts in C++.
#pragma once

#include <string>
#include <vector>

#include "fchps/components/battery/pack.hpp"
#include "fchps/framework/settings.hpp"

namespace fchps::battery {

// Named cell parameter sets, for files and settings.
enum class CellPreset { Smith, PaperTable1, PaperPackCell };
inline const std::vector<std::string> kCellPresetNames = {"smith", "paper-table1", "paper-pack-cell"};
inline CellParams cell_preset(CellPreset preset) {
  switch (preset) {
    case CellPreset::PaperTable1: return paper_table1();
    case CellPreset::PaperPackCell: return paper_pack().cell;
    case CellPreset::Smith: break;
  }
  return smith_cell();
}

// The mesh of a P2D cell as settings (n_neg, n_sep, n_pos, n_r).
inline const Fields<P2DMesh>& mesh_fields() {
  static const Fields<P2DMesh> fields = [] {
    Fields<P2DMesh> f;
    f.integer("n_neg", &P2DMesh::n_neg, 1, 2000, "finite volumes in the negative electrode")
        .integer("n_sep", &P2DMesh::n_sep, 1, 2000, "finite volumes in the separator")
        .integer("n_pos", &P2DMesh::n_pos, 1, 2000, "finite volumes in the positive electrode")
        .integer("n_r", &P2DMesh::n_r, 2, 2000, "radial nodes per particle")
        .choice("r_spacing", &P2DMesh::r_spacing, {"uniform", "geometric", "matched"},
                "radial node spacing (docs/battery-accuracy.md)")
        .real("r_stretch", &P2DMesh::r_stretch, "1", Range::closed(1, 1e4),
              "geometric spacing: centre interval over surface interval")
        .real("r_t_min", &P2DMesh::r_t_min, "1", Range::closed(1e-9, 1),
              "matched spacing: start of the matched window, in units of R^2/D");
    return f;
  }();
  return fields;
}

struct CellArgs {
  CellPreset cell = CellPreset::Smith;
  P2DMesh mesh;
};
inline const Fields<CellArgs>& cell_fields() {
  static const Fields<CellArgs> fields = [] {
    Fields<CellArgs> f;
    f.choice("parameter_set", &CellArgs::cell, kCellPresetNames,
             "cell parameter set (smith: Table 1 with the four corrections; paper-table1: as printed; paper-pack-cell: "
             "smith with the area of the paper's 10 Ah cells)")
        .nest("", &CellArgs::mesh, mesh_fields());
    return f;
  }();
  return fields;
}

struct SeriesStringArgs {
  CellPreset cell = CellPreset::Smith;
  int count = 4;
  double spread = 0.0;
  int seed = 1;
  double soc0 = 1.0;
  P2DMesh mesh;
  std::vector<CellParams> cells() const {
    return spread_cells(cell_preset(cell), count, spread, static_cast<unsigned>(seed));
  }
};
inline const Fields<SeriesStringArgs>& series_string_fields() {
  static const Fields<SeriesStringArgs> fields = [] {
    using A = SeriesStringArgs;
    Fields<A> f;
    f.choice("parameter_set", &A::cell, kCellPresetNames, "cell parameter set around which the cells spread")
        .integer("count", &A::count, 1, 10000, "cells in series, each modelled")
        .real("spread", &A::spread, "1", Range::closed(0, 0.3),
              "relative spread of plate area, D_s_n and R_f between cells (normal, clipped at 3 sigma)")
        .integer("seed", &A::seed, 0, 2147483647L, "seed of the spread")
        .real("soc0", &A::soc0, "1", Range::closed(0, 1), "initial SOC of every cell")
        .nest("", &A::mesh, mesh_fields());
    return f;
  }();
  return fields;
}

}  // namespace fchps::battery
