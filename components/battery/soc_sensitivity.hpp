// The sensitivity of the SOC estimate to the filter model's Table 2
// parameters (c_smax_p, c_smax_n, D_s_n, a_s_p, a_s_n, A): SocObserver's
// filter run again beside it on the same measurements, on Dual<6> seeded
// with the logarithmic derivatives, lane k = d/d ln p_k = p_k d/dp_k.
// A relative error delta on p_k moves the estimate by delta * d(k) to first
// order, at fixed measurements. Inputs `i` [A] and `v` [V] (the pack's, as
// SocObserver's); outputs `soc` (the estimate, equal to SocObserver's) and
// `dsoc_dln_<name>` for each parameter. The filter model is the observer's:
// SpmWithAnodeLag<Nr> or the SPMe (spme.hpp).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "fchps/components/battery/soc_observer.hpp"
#include "fchps/components/control/ekf_sensitivity_block.hpp"

namespace fchps::battery {

template <int Nr>
struct SocOfState {  // g(x) = the SOC of an SPM state (linear in x)
  SingleParticleModel<Nr> spm;
  template <class T> T operator()(const T* x) const { return spm.soc(x); }
};

template <int Nr = 4, class FilterModel = SpmWithAnodeLag<Nr>>
class SocSensitivity : public Composite {
 public:
  using Model = FilterModel;
  using Seeded = decltype(std::declval<const Model&>().template with_parameters<Dual<kTable2Count>>());
  using Block = control::EKFSensitivityBlock<Seeded, kTable2Count, SocOfState<Nr>>;
  using Observer = SocObserver<Nr, Model>;

  // The same filter model, options and covariances as the observer it shadows.
  SocSensitivity(std::string name, const Model& model, control::EkfOptions options,
                 typename Observer::Filter::Vx x0, typename Observer::Filter::Mx P0,
                 typename Observer::Filter::Mx Qc, typename Observer::Filter::My Rd, double n_series,
                 double n_parallel = 1.0)
      : Composite(std::move(name)),
        i_cell(add<control::Gain>("i_cell", 1.0 / n_parallel, "A")),
        v_cell(add<control::Gain>("v_cell", 1.0 / n_series, "V")),
        filter(add<Block>("filter", seeded(model), options, x0, P0, Qc, Rd, SocOfState<Nr>{cathode_model(model)})) {
    connect(i_cell.y, filter.u(0));
    connect(v_cell.y, filter.y(0));
    i = &expose(i_cell.u, "i");
    v = &expose(v_cell.u, "v");
    soc = &expose(filter.value(), "soc");
    for (int k = 0; k < kTable2Count; ++k) d.push_back(&expose(filter.d(k), std::string("dsoc_dln_") + kTable2Names[k]));
  }
  std::string type_name() const override { return "battery.SocSensitivity"; }

  // The model with lane k seeded as p_k: the derivative with respect to ln p_k.
  static Seeded seeded(const Model& model) {
    Seeded m = model.template with_parameters<Dual<kTable2Count>>();
    auto& spm = cathode_model(m);
    for (int k = 0; k < kTable2Count; ++k) spm.table2(k).d[k] = cathode_model(model).table2(k);
    return m;
  }

  control::Gain& i_cell;
  control::Gain& v_cell;
  Block& filter;
  Port* i = nullptr;
  Port* v = nullptr;
  Port* soc = nullptr;
  std::vector<Port*> d;  // dsoc_dln_<kTable2Names[k]>
};

}  // namespace fchps::battery
