#include "fchps/systems/addons.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <type_traits>

#include "fchps/components/battery/paper_filter.hpp"
#include "fchps/components/battery/soc_sensitivity.hpp"
#include "fchps/components/control/continuous.hpp"
#include "fchps/components/control/math.hpp"

namespace fchps {

namespace {

const char* const kShadowName = "ekf_nominal";

struct Addon {
  const char* name;
  const char* help;
  void (*attach)(SystemBuild&);
};

// The one loop filter the add-ons shadow, and the composite at the top.
struct LoopFilter {
  Composite* root = nullptr;
  const battery::PaperSocObserver* filter = nullptr;
};
LoopFilter loop_filter(SystemBuild& b, const char* addon) {
  auto* root = dynamic_cast<Composite*>(b.model.get());
  std::vector<const battery::PaperSocObserver*> found;
  b.model->visit([&](const Component& c) {
    const auto* f = dynamic_cast<const battery::PaperSocObserver*>(&c);
    if (f && f->name() != kShadowName) found.push_back(f);  // the loop's filter, not the shadow
  });
  if (!root || found.size() != 1)
    throw SettingError(std::string("addon.") + addon + " needs a system with exactly one battery.PaperSocObserver (found " +
                       std::to_string(found.size()) + ")");
  return {root, found.front()};
}

// The recipe without its model errors.
battery::PaperFilter nominal(const battery::PaperFilter& r) {
  battery::PaperFilter n = r;
  n.errors = {};
  return n;
}

// A quadrature y = int u^2 dt of a signal, named `name` (its output is name.y).
void add_square_integral(Composite& sys, const std::string& name, Port& signal) {
  auto& sq = sys.add<control::StaticFunction<control::Square>>(name + "_sq", control::Square{});
  auto& integral = sys.add<control::Integrator>(name);
  sys.connect(signal, sq.u);
  sys.connect(sq.y, integral.u);
}

double duration(const RunData& d) { return d.recorder.times().back() - d.recorder.times().front(); }

void attach_nominal_shadow(SystemBuild& b) {
  const LoopFilter loop = loop_filter(b, "nominal_shadow");
  Composite& sys = *loop.root;
  auto& shadow = sys.add<battery::PaperSocObserver>(kShadowName, nominal(loop.filter->recipe()));
  sys.connect(*loop.filter->i, *shadow.i);  // the same measured signals
  sys.connect(*loop.filter->v, *shadow.v);
  auto& soc_error = sys.add<control::Sum>("soc_error", std::vector<double>{1.0, -1.0});
  sys.connect(*shadow.soc, soc_error.u(0));
  sys.connect(*loop.filter->soc, soc_error.u(1));
  add_square_integral(sys, "soc_error_cost", soc_error.y);
  const std::string loop_soc = loop.filter->path() + ".soc";
  for (const char* name : {"ekf_nominal.soc", "soc_error_cost.y"}) b.needs.push_back(name);
  b.needs.push_back(loop_soc);
  b.figures.push_back([loop_soc](const RunData& d, Figures& f) {
    // Eq. (27): int (soc_nominal - soc_loop)^2 dt over the run, and as a mean
    // square in SOC percentage points (Table 2's "% on SOC mean square error").
    const double integral = d.recorder.column("soc_error_cost.y").back(), T = duration(d);
    f.push_back({"soc_estimate_mse_integral_s", integral});
    f.push_back({"soc_estimate_mse_pct2", T > 0 ? 1e4 * integral / T : std::nan("")});
    const auto nominal = d.recorder.column("ekf_nominal.soc"), loop = d.recorder.column(loop_soc);
    double worst = 0;
    for (std::size_t k = 0; k < nominal.size(); ++k) worst = std::max(worst, std::abs(nominal[k] - loop[k]));
    f.push_back({"soc_estimate_max_difference", worst});
  });
}

void attach_soc_sensitivity(SystemBuild& b) {
  const LoopFilter loop = loop_filter(b, "soc_sensitivity");
  Composite& sys = *loop.root;
  const battery::PaperFilter recipe = nominal(loop.filter->recipe());
  battery::with_filter_model(recipe, [&](const auto& model) {
    using Sensitivity = battery::SocSensitivity<battery::kPaperFilterNodes, std::decay_t<decltype(model)>>;
    const auto f = battery::filter_matrices(model, recipe.design);
    auto& sens = sys.add<Sensitivity>("ekf_sensitivity", model, f.options, f.x0, f.P0, f.Qc, f.Rd,
                                      recipe.pack.n_series, recipe.pack.n_parallel);
    sys.connect(*loop.filter->i, *sens.i);
    sys.connect(*loop.filter->v, *sens.v);
    for (int k = 0; k < battery::kTable2Count; ++k)
      add_square_integral(sys, std::string("soc_sensitivity_cost_") + battery::kTable2Names[k], *sens.d[k]);
    // Table 2's last row perturbs c_smax,p and c_smax,n together: the cross term too.
    auto& cross = sys.add<control::Product>("soc_sensitivity_cross");
    auto& cross_cost = sys.add<control::Integrator>("soc_sensitivity_cost_c_smax_p_c_smax_n");
    sys.connect(*sens.d[0], cross.u1);
    sys.connect(*sens.d[1], cross.u2);
    sys.connect(cross.y, cross_cost.u);
  });

  b.needs.push_back("ekf_sensitivity.soc");
  for (const char* p : battery::kTable2Names) {
    b.needs.push_back(std::string("ekf_sensitivity.dsoc_dln_") + p);
    b.needs.push_back(std::string("soc_sensitivity_cost_") + p + ".y");
  }
  b.needs.push_back("soc_sensitivity_cost_c_smax_p_c_smax_n.y");
  const std::string loop_soc = loop.filter->path() + ".soc";
  const bool loop_is_nominal = !loop.filter->recipe().errors.any();
  if (loop_is_nominal) b.needs.push_back(loop_soc);
  b.figures.push_back([loop_soc, loop_is_nominal](const RunData& d, Figures& out) {
    // Table 2 to first order: p (1 + delta) moves the estimate by eps d soc_hat / d ln p,
    // eps = ln(1 + delta), so e% ~ eps^2 (1/T) int (100 d soc_hat / d ln p)^2 dt.
    const double T = duration(d);
    for (const char* p : battery::kTable2Names) {
      const double integral = d.recorder.column(std::string("soc_sensitivity_cost_") + p + ".y").back();
      out.push_back({std::string("soc_sensitivity_msq_") + p, T > 0 ? 1e4 * integral / T : std::nan("")});
    }
    const double cross = d.recorder.column("soc_sensitivity_cost_c_smax_p_c_smax_n.y").back();
    out.push_back({"soc_sensitivity_cross_c_smax_p_c_smax_n", T > 0 ? 1e4 * cross / T : std::nan("")});
    // The dual filter's own estimate against a nominal filter's (the shadow, or the loop's
    // when it has no model error): the same samples, the same recursion.
    const bool shadow = d.recorder.has("ekf_nominal.soc");
    if (shadow || loop_is_nominal) {
      const auto nominal = d.recorder.column(shadow ? "ekf_nominal.soc" : loop_soc);
      const auto dual = d.recorder.column("ekf_sensitivity.soc");
      double worst = 0;
      for (std::size_t k = 0; k < nominal.size(); ++k) worst = std::max(worst, std::abs(nominal[k] - dual[k]));
      out.push_back({"soc_sensitivity_value_difference", worst});
    }
  });
}

const Addon kAddons[] = {
    {"nominal_shadow", "a nominal SOC filter beside the loop's on the same measurements, and eq. (27) (Table 2)",
     attach_nominal_shadow},
    {"soc_sensitivity", "d soc_hat / d ln p of the filter's six Table 2 parameters by AD, and their quadratures",
     attach_soc_sensitivity},
};

}  // namespace

std::vector<SettingSpec> addon_specs() {
  std::vector<SettingSpec> out;
  for (const Addon& a : kAddons) out.push_back({std::string("addon.") + a.name, "1", a.help, SettingKind::Flag, {}, {}, 0});
  return out;
}

void attach_addons(SystemBuild& build, const GivenValues& given) {
  for (const Addon& a : kAddons) {
    const SettingSpec spec{std::string("addon.") + a.name, "1", a.help, SettingKind::Flag, {}, {}, 0};
    const Given* g = given.find(spec.key);
    if (g && read_flag(spec, *g)) a.attach(build);
  }
}

}  // namespace fchps
