// The battery domain's component types (components/library.hpp).
#include "fchps/components/battery/battery_args.hpp"
#include "fchps/components/battery/p2d_cell.hpp"
#include "fchps/components/battery/pack.hpp"
#include "fchps/components/battery/paper_filter.hpp"
#include "fchps/components/battery/spm.hpp"
#include "fchps/components/battery/thevenin_cell.hpp"
#include "fchps/components/library.hpp"

namespace fchps::battery {

namespace {

struct PackArgs {
  CellPreset cell = CellPreset::PaperPackCell;
  int n_series = 28, n_parallel = 1;
  P2DMesh mesh;
};
struct FilterArgs {
  CellPreset cell = CellPreset::PaperPackCell;
  int n_series = 28, n_parallel = 1;
  double soc_anchor = 0.5;
  SocFilterDesign design;
  CellModelErrors errors;
};

// A 10 Ah NMC/graphite cell's OCV, a common shape (the tests use their own tables).
struct TheveninArgs {
  std::vector<double> ocv_soc{0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  std::vector<double> ocv_V{3.00, 3.45, 3.55, 3.61, 3.66, 3.71, 3.79, 3.87, 3.96, 4.06, 4.18};
};

template <class A>
Fields<A>& cell_choice(Fields<A>& f, const char* help) {
  return f.choice("parameter_set", &A::cell, kCellPresetNames, help);
}

}  // namespace

void register_types(ComponentRegistry& r) {
  r.add("battery.P2DCell", "pseudo-two-dimensional lithium-ion cell (Di Domenico et al. 2010, eqs. 3-11), pins p, n",
        cell_fields(), [](const std::string& name, const CellArgs& a) {
          return std::make_unique<P2DCell>(name, cell_preset(a.cell), a.mesh);
        });
  r.add("battery.PackScaler", "ideal N_s x N_p scaling two-port: one cell stands for a pack (pins a, b to the cell; p, n)",
        make_as<PackScaler>());
  Fields<PackArgs> pack;
  cell_choice(pack, "cell parameter set of every cell")
      .integer("n_series", &PackArgs::n_series, 1, 10000, "cells in series")
      .integer("n_parallel", &PackArgs::n_parallel, 1, 10000, "strings in parallel")
      .nest("", &PackArgs::mesh, mesh_fields());
  r.add("battery.ScaledPack", "N_s x N_p pack of identical P2D cells at the cost of one (cell, scale; pins p, n)", pack,
        [](const std::string& name, const PackArgs& a) {
          return std::make_unique<ScaledPack>(name, a.n_series, a.n_parallel, cell_preset(a.cell), a.mesh);
        });
  r.add("battery.SeriesString", "K individually modelled P2D cells in series (cell0 .. cell<K-1>; pins p, n)",
        series_string_fields(), [](const std::string& name, const SeriesStringArgs& a) {
          return std::make_unique<SeriesString>(name, a.cells(), a.mesh, a.soc0);
        });
  Fields<CellArgs> spm;
  cell_choice(spm, "cell parameter set");
  r.add("battery.SpmCell", "single-particle model of a cell, 4 cathode shells (pins p, n)", spm,
        [](const std::string& name, const CellArgs& a) { return std::make_unique<SpmCell<4>>(name, cell_preset(a.cell)); });
  Fields<TheveninArgs> thevenin;
  thevenin.reals("ocv_soc", &TheveninArgs::ocv_soc, "1", Range::closed(-0.5, 1.5), 2, "SOC points of the OCV table")
      .reals("ocv_V", &TheveninArgs::ocv_V, "V", Range::closed(0, 1e4), 2, "open-circuit voltage at those points");
  r.add("battery.TheveninCell",
        "equivalent-circuit cell: OCV(SOC) table, R0, one R1-C1 pair, Coulomb-counted SOC (pins p, n)", thevenin,
        [](const std::string& name, const TheveninArgs& a) {
          return std::make_unique<TheveninCell>(name, a.ocv_soc, a.ocv_V);
        });
  Fields<FilterArgs> filter;
  cell_choice(filter, "cell parameter set of the filter's model")
      .integer("n_series", &FilterArgs::n_series, 1, 10000, "cells in series of the measured pack")
      .integer("n_parallel", &FilterArgs::n_parallel, 1, 10000, "strings in parallel of the measured pack")
      .real("soc_anchor", &FilterArgs::soc_anchor, "1", Range::closed(0, 1),
            "SOC at which the model's electrodes sit in their windows (the plant's start)")
      .nest("", &FilterArgs::design, soc_filter_fields())
      .nest("model_error.", &FilterArgs::errors, model_error_fields());
  r.add("battery.PaperSocObserver",
        "the paper's EKF (section 1.2) on the 11-node SPM with anode lag or the SPMe (model = spm | spme): inputs i [A], v [V] of the pack; output soc",
        filter, [](const std::string& name, const FilterArgs& a) {
          PaperFilter recipe;
          recipe.pack.cell = cell_preset(a.cell);
          recipe.pack.n_series = a.n_series;
          recipe.pack.n_parallel = a.n_parallel;
          recipe.soc_anchor = a.soc_anchor;
          recipe.design = a.design;
          recipe.errors = a.errors;
          return std::make_unique<PaperSocObserver>(name, recipe);
        });
}

}  // namespace fchps::battery
