// The paper's state-of-charge estimator (§1.2, Fig. 2): an Extended Kalman
// Filter on the reduced single-particle model of one cell of the pack,
// measuring the pack current and voltage and estimating the cathode-based
// SOC (the paper's C_s,p hat). A Composite of
//   i_cell = i / N_p, v_cell = v / N_s       (the measured pack -> one cell)
//   filter = EKFBlock<Model>  (u = i_cell, y = v_cell; by default
//            SpmWithAnodeLag<Nr>: the paper's Nr cathode nodes plus the anode
//            surface lag, spm.hpp; or the SPMe of spme.hpp, whose first
//            Nr + 1 states are the same)
//   soc    = SOC of the filter's state (SpmSoc)
// with inputs `i` [A] (discharge positive) and `v` [V] and output `soc`.
#pragma once

#include <string>

#include "fchps/components/battery/spm.hpp"
#include "fchps/components/control/ekf_block.hpp"
#include "fchps/components/control/math.hpp"
#include "fchps/framework/text.hpp"

namespace fchps::battery {

// soc = SOC of a single-particle state, from its radial nodes (inputs x0..).
template <int Nr>
class SpmSoc : public Atomic<SpmSoc<Nr>> {
  using Base = Atomic<SpmSoc<Nr>>;

 public:
  SpmSoc(std::string name, SingleParticleModel<Nr> model) : Base(std::move(name)), model_(std::move(model)) {
    for (int k = 0; k < Nr; ++k) x_.push_back(std::make_unique<RealInput>(*this, numbered("x", static_cast<std::size_t>(k))));
  }
  std::string type_name() const override { return "battery.SpmSoc"; }
  RealInput& x(int k) const { return *x_.at(k); }
  RealOutput soc{*this, "soc"};
  template <class T> void equations(Local<T>& e) const {
    T x[Nr];
    for (int k = 0; k < Nr; ++k) x[k] = e(x_[k]->u);
    e[definition] = e(soc.y) - model_.soc(x);
  }

 private:
  SingleParticleModel<Nr> model_;
  std::vector<std::unique_ptr<RealInput>> x_;
  Eq definition = this->equation("soc");
};

// The cathode particle model of a filter model (its first Nr states).
template <int Nr, class P>
const SingleParticleModel<Nr, P>& cathode_model(const SpmWithAnodeLag<Nr, P>& m) {
  return m.spm;
}
template <int Nr, class P>
SingleParticleModel<Nr, P>& cathode_model(SpmWithAnodeLag<Nr, P>& m) {
  return m.spm;
}

// The observer's parts added to `self` (i_cell, v_cell, filter,
// soc_of_state, connected), and its exposed ports.
struct SocObserverPorts {
  Port* i;
  Port* v;
  Port* soc;
};
template <int Nr, class Model, class Filter = control::EKFBlock<Model>>
SocObserverPorts add_soc_observer_parts(Composite& self, const Model& model, typename Filter::Filter::Options options,
                                        typename Filter::Vx x0, typename Filter::Mx P0, typename Filter::Mx Qc,
                                        typename Filter::My Rd, double n_series, double n_parallel = 1.0,
                                        typename Filter::OutputHold hold = Filter::OutputHold::Ramp) {
  auto& i_cell = self.add<control::Gain>("i_cell", 1.0 / n_parallel, "A");
  auto& v_cell = self.add<control::Gain>("v_cell", 1.0 / n_series, "V");
  auto& filter = self.add<Filter>("filter", model, options, x0, P0, Qc, Rd, hold);
  auto& soc_out = self.add<SpmSoc<Nr>>("soc_of_state", cathode_model(model));
  self.connect(i_cell.y, filter.u(0));
  self.connect(v_cell.y, filter.y(0));
  for (int k = 0; k < Nr; ++k) self.connect(filter.x(k), soc_out.x(k));
  return {&self.expose(i_cell.u, "i"), &self.expose(v_cell.u, "v"), &self.expose(soc_out.soc, "soc")};
}

template <int Nr = 4, class FilterModel = SpmWithAnodeLag<Nr>>
class SocObserver : public Composite {
 public:
  using Model = FilterModel;
  using Filter = control::EKFBlock<Model>;

  SocObserver(std::string name, const Model& model, typename Filter::Filter::Options options,
              typename Filter::Vx x0, typename Filter::Mx P0, typename Filter::Mx Qc, typename Filter::My Rd,
              double n_series, double n_parallel = 1.0,
              typename Filter::OutputHold hold = Filter::OutputHold::Ramp)
      : Composite(std::move(name)),
        i_cell(add<control::Gain>("i_cell", 1.0 / n_parallel, "A")),
        v_cell(add<control::Gain>("v_cell", 1.0 / n_series, "V")),
        filter(add<Filter>("filter", model, options, x0, P0, Qc, Rd, hold)),
        soc_out(add<SpmSoc<Nr>>("soc_of_state", cathode_model(model))) {
    connect(i_cell.y, filter.u(0));
    connect(v_cell.y, filter.y(0));
    for (int k = 0; k < Nr; ++k) connect(filter.x(k), soc_out.x(k));
    i = &expose(i_cell.u, "i");
    v = &expose(v_cell.u, "v");
    soc = &expose(soc_out.soc, "soc");
  }
  std::string type_name() const override { return "battery.SocObserver"; }

  control::Gain& i_cell;
  control::Gain& v_cell;
  Filter& filter;
  SpmSoc<Nr>& soc_out;
  Port* i = nullptr;
  Port* v = nullptr;
  Port* soc = nullptr;
};

}  // namespace fchps::battery
