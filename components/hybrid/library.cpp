// The hybrid power domain's component types (components/library.hpp).
#include "fchps/components/battery/paper_filter.hpp"
#include "fchps/components/hybrid/power_split_controller.hpp"
#include "fchps/components/library.hpp"

namespace fchps::hybrid {

namespace {

// What the controller believes of the battery: the paper's pack (its OCV
// table, Fig. 5, and the capacity of the filter's cell model with its model
// errors), or a given OCV table and capacity (an equivalent-circuit pack).
enum class OcvSource { PaperPack, Table };
struct SplitArgs {
  OcvSource ocv = OcvSource::PaperPack;
  double soc_anchor = 0.5;
  battery::CellModelErrors errors;
  std::vector<double> ocv_V{100.0, 110.0};  // pack OCV at SOC = k / (n - 1)
  double capacity_Ah = 10.0;
  double L_H = 1.0;
  PowerSplitDesign design;
  std::vector<double> s_design{20e3, 250.0};
};

// An OCV table from voltages on a uniform SOC grid, slopes by finite differences.
battery::OcvTable table_from(const std::vector<double>& v) {
  const int n = static_cast<int>(v.size());
  const double h = 1.0 / (n - 1);
  std::vector<double> dv(n);
  for (int k = 0; k < n; ++k) {
    const int a = k == 0 ? 0 : k - 1, b = k == n - 1 ? n - 1 : k + 1;
    dv[k] = (v[b] - v[a]) / ((b - a) * h);
  }
  return battery::OcvTable(v, dv);
}

}  // namespace

PowerSplitModel paper_pack_split_model(double soc_anchor, const battery::CellModelErrors& errors, double L_H) {
  const battery::PackParams pack = battery::paper_pack();
  PowerSplitModel m{battery::pack_ocv_table(pack)};
  m.L_H = L_H;
  m.Q_max_C = battery::believed_cell(pack.cell, soc_anchor, errors).capacity_Ah() * 3600.0 * pack.n_parallel;
  return m;
}

void register_types(ComponentRegistry& r) {
  Fields<SplitArgs> split;
  split.choice("ocv", &SplitArgs::ocv, {"paper-pack", "table"},
               "the battery model: the paper's pack (its OCV table and filter-model capacity) or ocv_V / capacity_Ah")
      .real("soc_anchor", &SplitArgs::soc_anchor, "1", Range::closed(0, 1), "paper-pack: the plant's start SOC")
      .nest("model_error.", &SplitArgs::errors, battery::model_error_fields())
      .reals("ocv_V", &SplitArgs::ocv_V, "V", Range::above(0, 1e5), 2, "table: pack OCV at SOC = 0, 1/(n-1), ..., 1")
      .real("capacity_Ah", &SplitArgs::capacity_Ah, "Ah", Range::above(0, 1e6), "table: pack capacity")
      .real("L_H", &SplitArgs::L_H, "H", Range::above(0, 1e3), "the converter inductance of the model (eq. 18a)")
      .nest("", &SplitArgs::design, power_split_fields())
      .reals("s_design", &SplitArgs::s_design, "1", Range::closed(-1e9, 1e9), 2,
             "first scheduling point: P_load [W], v_st [V]");
  r.add("hybrid.PowerSplitLQR",
        "the paper's LQ power split (section 2.2): inputs x0 = I_conv, x1 = SOC, s0 = P_load, s1 = v_st; output u0 = D",
        split, [](const std::string& name, const SplitArgs& a) {
          PowerSplitModel model = a.ocv == OcvSource::PaperPack ? paper_pack_split_model(a.soc_anchor, a.errors, a.L_H)
                                                                : PowerSplitModel{table_from(a.ocv_V)};
          if (a.ocv == OcvSource::Table) {
            model.L_H = a.L_H;
            model.Q_max_C = a.capacity_Ah * 3600.0;
          }
          return std::make_unique<PowerSplitController>(name, model, a.design, a.s_design);
        });
}

}  // namespace fchps::hybrid
