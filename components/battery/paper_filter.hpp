// The state-of-charge estimator of Di Domenico et al. 2010 (§1.2) as one
// design: the filter's own cell model (the single-particle model of the
// pack's cell, with the model errors of Fig. 6 and Table 2 applied to the
// filter's copy, never to the plant), its sampling and its covariances.
// The FCHPS schematic, model files (battery.PaperSocObserver) and the
// studies' add-ons (a nominal shadow filter, the AD sensitivities) all build
// the filter from this one recipe.
#pragma once

#include <string>
#include <vector>

#include "fchps/components/battery/battery_args.hpp"
#include "fchps/components/battery/pack.hpp"
#include "fchps/components/battery/soc_observer.hpp"
#include "fchps/components/battery/spm.hpp"
#include "fchps/components/battery/spme.hpp"
#include "fchps/framework/settings.hpp"

namespace fchps::battery {

// Relative errors of a model's cell parameters: each parameter is multiplied
// by (1 + relative) (1 + its own), the area by (1 + area) only.
struct CellModelErrors {
  double relative = 0, c_smax_p = 0, c_smax_n = 0, D_s_n = 0, D_s_p = 0, a_s_p = 0, a_s_n = 0, area = 0;
  bool any() const {
    return relative != 0 || c_smax_p != 0 || c_smax_n != 0 || D_s_n != 0 || D_s_p != 0 || a_s_p != 0 || a_s_n != 0 ||
           area != 0;
  }
};
inline const Fields<CellModelErrors>& model_error_fields() {
  static const Fields<CellModelErrors> fields = [] {
    using E = CellModelErrors;
    const Range r = Range::above(-1.0, 10.0);  // a relative error: above -100 %
    Fields<E> f;
    f.real("relative", &E::relative, "1", r, "relative error on c_smax, D_s and a_s of both electrodes (Fig. 6)")
        .real("c_smax_p", &E::c_smax_p, "1", r, "relative error on the cathode's maximum concentration")
        .real("c_smax_n", &E::c_smax_n, "1", r, "relative error on the anode's maximum concentration")
        .real("D_s_n", &E::D_s_n, "1", r, "relative error on the anode's solid diffusivity")
        .real("D_s_p", &E::D_s_p, "1", r, "relative error on the cathode's solid diffusivity")
        .real("a_s_p", &E::a_s_p, "1", r, "relative error on the cathode's specific area")
        .real("a_s_n", &E::a_s_n, "1", r, "relative error on the anode's specific area")
        .real("area", &E::area, "1", r, "relative error on the plate area");
    return f;
  }();
  return fields;
}

// The filter's cell model: the paper's single particle with the anode
// surface lag (spm.hpp), or the SPMe (spme.hpp), which adds the electrolyte.
// docs/fchps.md measures both as the FCHPS's filter.
enum class FilterCellModel { spm, spme };

// The filter's model, sampling, initial estimate and covariances (§1.2).
struct SocFilterDesign {
  FilterCellModel model = FilterCellModel::spm;
  double sample_time_s = 1.0;
  double soc0 = 0.5;            // the filter's initial estimate
  double sigma_soc0 = 0.1;      // its standard deviation
  double sigma_v_V = 5e-3;      // cell-voltage measurement noise the filter assumes
  double q_theta_per_s = 1e-10; // process-noise intensity per radial node
};
inline const Fields<SocFilterDesign>& soc_filter_fields() {
  static const Fields<SocFilterDesign> fields = [] {
    using D = SocFilterDesign;
    Fields<D> f;
    f.choice("model", &D::model, {"spm", "spme"},
             "the filter's cell model: spm (the paper's, with the anode lag) or spme (with the electrolyte)")
        .real("sample_time_s", &D::sample_time_s, "s", Range::closed(1e-3, 3600), "the EKF's sample time")
        .real("soc0", &D::soc0, "1", Range{0, 1, true, true}, "the filter's initial SOC estimate")
        // Lower ends where the variance sigma^2 is still a positive double
        // (1e-308 squares to 0: a covariance that is not positive definite).
        .real("sigma_soc0", &D::sigma_soc0, "1", Range::closed(1e-9, 1), "standard deviation of the initial estimate")
        .real("sigma_v_V", &D::sigma_v_V, "V", Range::closed(1e-9, 10), "cell-voltage noise the filter assumes")
        .real("q_theta_per_s", &D::q_theta_per_s, "1/s", Range::closed(0, 1),
              "process-noise intensity per radial node");
    return f;
  }();
  return fields;
}

// The whole recipe: the pack the filter measures, the SOC its model's
// lithium balance is anchored at (the plant's start), the design, the errors.
struct PaperFilter {
  PackParams pack = paper_pack();
  double soc_anchor = 0.5;
  SocFilterDesign design;
  CellModelErrors errors;
};

inline constexpr int kPaperFilterNodes = 11;  // radial nodes: the plant's particle mesh (docs/fchps.md)
using PaperSpm = SingleParticleModel<kPaperFilterNodes>;
using PaperFilterModel = SpmWithAnodeLag<kPaperFilterNodes>;
// The SPMe on the same particle: 3/2/3 electrolyte cells (docs/fchps.md).
using PaperSpmeModel = SpmeModel<kPaperFilterNodes, 3, 2, 3>;

// The filter's (or a controller's) view of the cell: the pack's cell with the errors on its own copy.
inline PaperSpm believed_cell(const CellParams& cell, double soc_anchor, const CellModelErrors& e) {
  PaperSpm m = PaperSpm::from(cell, soc_anchor);
  const double k = 1.0 + e.relative;
  m.c_smax_p *= k * (1.0 + e.c_smax_p);
  m.c_smax_n *= k * (1.0 + e.c_smax_n);
  m.D_s_n *= k * (1.0 + e.D_s_n);
  m.D_s_p *= k * (1.0 + e.D_s_p);
  m.a_s_n *= k * (1.0 + e.a_s_n);
  m.a_s_p *= k * (1.0 + e.a_s_p);
  m.A *= 1.0 + e.area;
  return m;
}

// Calls f with the recipe's filter model (a PaperFilterModel or a
// PaperSpmeModel): the model's type decides the filter's size, so code that
// builds a filter is written once as a generic f.
template <class F> void with_filter_model(const PaperFilter& r, F&& f) {
  const PaperSpm spm = believed_cell(r.pack.cell, r.soc_anchor, r.errors);
  if (r.design.model == FilterCellModel::spme) {
    PaperSpmeModel m = PaperSpmeModel::from(r.pack.cell, r.soc_anchor);
    m.lag.spm = spm;  // the errors sit on the particle; the electrolyte is the pack cell's
    f(m);
  } else {
    f(PaperFilterModel{spm});
  }
}

// The EKF's options, initial estimate and covariances for a filter model.
template <class Model> struct FilterMatrices {
  using Filter = typename control::EKFBlock<Model>;
  control::EkfOptions options;
  typename Filter::Vx x0;
  typename Filter::Mx P0, Qc;
  typename Filter::My Rd;
};
template <class Model> FilterMatrices<Model> filter_matrices(const Model& model, const SocFilterDesign& d) {
  using M = FilterMatrices<Model>;
  constexpr int Nr = kPaperFilterNodes;
  M f{{d.sample_time_s, 10, control::EkfNoiseDiscretization::VanLoan}, {}, {}, {}, {}};
  f.x0 = typename M::Filter::Vx(model.uniform_state(d.soc0).data());
  const PaperSpm& spm = cathode_model(model);
  const double theta_sd = d.sigma_soc0 * (spm.theta0_p - spm.theta100_p);
  // A SOC error moves all cathode nodes together: a fully correlated prior, plus a little
  // independent spread; the anode lag state (and the SPMe's electrolyte) starts known (at rest).
  f.P0 = M::Filter::Mx::Identity() * 1e-8;
  f.P0.template topLeftCorner<Nr, Nr>().array() += theta_sd * theta_sd;
  f.Qc = M::Filter::Mx::Identity() * d.q_theta_per_s;
  f.Rd = M::Filter::My::Constant(d.sigma_v_V * d.sigma_v_V);
  return f;
}

// The paper's observer built from its recipe, which it keeps (the studies'
// add-ons read it to build a nominal twin on the same measurements): the
// parts of a SocObserver (soc_observer.hpp) on the recipe's filter model.
// Inputs i [A] (pack discharge current), v [V] (pack voltage); output soc.
class PaperSocObserver : public Composite {
 public:
  PaperSocObserver(std::string name, const PaperFilter& recipe) : Composite(std::move(name)), recipe_(recipe) {
    with_filter_model(recipe_, [&](const auto& model) {
      const auto f = filter_matrices(model, recipe_.design);
      const SocObserverPorts ports = add_soc_observer_parts<kPaperFilterNodes>(
          *this, model, f.options, f.x0, f.P0, f.Qc, f.Rd, recipe_.pack.n_series, recipe_.pack.n_parallel);
      i = ports.i;
      v = ports.v;
      soc = ports.soc;
    });
  }
  std::string type_name() const override { return "battery.PaperSocObserver"; }
  const PaperFilter& recipe() const { return recipe_; }

  Port* i = nullptr;
  Port* v = nullptr;
  Port* soc = nullptr;

 private:
  PaperFilter recipe_;
};

}  // namespace fchps::battery
