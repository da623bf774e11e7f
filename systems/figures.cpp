#include "fchps/systems/figures.hpp"

#include <algorithm>
#include <cmath>

#include "fchps/components/fuelcell/pukrushpan2004.hpp"
#include "fchps/components/gas/gas_port.hpp"
#include "fchps/framework/text.hpp"

namespace fchps {

namespace {

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

double trapezoid(const std::vector<double>& t, const std::vector<double>& f) {
  double sum = 0;
  for (std::size_t k = 1; k < t.size(); ++k) sum += 0.5 * (t[k] - t[k - 1]) * (f[k] + f[k - 1]);
  return sum;
}

// Every role with `prefix` ("energy.in."): (label, columns).
std::vector<std::pair<std::string, std::vector<std::string>>> labelled(const Roles& roles, const std::string& prefix) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& [name, names] : roles)
    if (starts_with(name, prefix)) out.emplace_back(name.substr(prefix.size()), names);
  return out;
}

const std::string& one(const Roles& roles, const std::string& name) {
  const auto* names = role(roles, name);
  if (!names || names->size() != 1) throw SettingError("role '" + name + "' needs exactly one name");
  return names->front();
}

double number_of(const Roles& roles, const std::string& name) {
  const std::string& text = one(roles, name);
  double x = 0;
  if (!parse_double(text, x)) throw SettingError("role '" + name + "': '" + text + "' is not a number");
  return x;
}

// Sum of the columns at each output.
std::vector<double> summed(const Recorder& r, const std::vector<std::string>& names) {
  std::vector<double> out(r.times().size(), 0.0);
  for (const auto& n : names) {
    const auto c = r.column(n);
    for (std::size_t k = 0; k < out.size(); ++k) out[k] += c[k];
  }
  return out;
}

void add_needs(SystemBuild& b, const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (std::find(b.needs.begin(), b.needs.end(), n) == b.needs.end()) b.needs.push_back(n);
}

}  // namespace

const std::vector<std::string>& known_roles() {
  static const std::vector<std::string> roles = {
      "bus.in.<label>",    "bus.out.<label>",    "lambda_O2",           "plateaus",          "hydrogen.current",
      "cost",              "cost.from_s",        "energy.in.<label>",   "energy.out.<label>", "energy.stored.<label>",
      "soc",               "soc.estimate",       "discharge.current",   "discharge.voltage", "final.<name>",
      "spread.<name>",     "counter.<name>"};
  return roles;
}

const std::vector<std::string>* role(const Roles& roles, const std::string& name) {
  for (const auto& [n, names] : roles)
    if (n == name) return &names;
  return nullptr;
}

void add_role_figures(SystemBuild& b) {
  const Roles roles = b.roles;
  for (const auto& [name, names] : roles) {
    const bool known = std::any_of(known_roles().begin(), known_roles().end(), [&](const std::string& k) {
      const auto open = k.find('<');
      return open == std::string::npos ? k == name : starts_with(name, k.substr(0, open)) && name.size() > open;
    });
    if (!known)
      throw SettingError("unknown role '" + name + "' (known: " + join_names(known_roles(), 30) + ")");
    if (names.empty()) throw SettingError("role '" + name + "' names nothing");
  }

  b.figures.push_back([](const RunData& d, Figures& out) {
    const double wall = d.simulation.stats().wall_time_s;
    out.push_back({"real_time_factor", wall > 0 ? (d.simulation.time() - d.simulation.options().t0) / wall : 0.0});
  });

  const auto bus_in = labelled(roles, "bus.in."), bus_out = labelled(roles, "bus.out.");
  if (!bus_in.empty() && !bus_out.empty()) {
    std::vector<std::string> in, out;
    for (const auto& [label, names] : bus_in) in.insert(in.end(), names.begin(), names.end());
    for (const auto& [label, names] : bus_out) out.insert(out.end(), names.begin(), names.end());
    add_needs(b, in);
    add_needs(b, out);
    b.figures.push_back([in, out](const RunData& d, Figures& f) {
      const auto p_in = summed(d.recorder, in), p_out = summed(d.recorder, out);
      double worst = 0;
      for (std::size_t k = 0; k < p_in.size(); ++k)
        worst = std::max(worst, std::abs(p_in[k] - p_out[k]) / std::max(1.0, std::abs(p_out[k])));
      f.push_back({"bus_power_balance_max_rel_error", worst});
    });
  }

  if (role(roles, "lambda_O2")) {
    const std::string lambda = one(roles, "lambda_O2");
    add_needs(b, {lambda});
    const std::string plateaus = role(roles, "plateaus") ? one(roles, "plateaus") : "";
    b.figures.push_back([lambda, plateaus](const RunData& d, Figures& f) {
      const auto& t = d.recorder.times();
      const auto l = d.recorder.column(lambda);
      f.push_back({"lambda_O2_min", *std::min_element(l.begin(), l.end())});
      f.push_back({"lambda_O2_max", *std::max_element(l.begin(), l.end())});
      if (plateaus.empty()) return;
      // The plateaus' starts: the part's time events; lambda at the end of each
      // is the last output before the next start (or the end of the run).
      std::vector<double> starts;
      for (const auto& L : d.simulation.assembly().leaves())
        if (L.component->path() == plateaus)
          starts = L.component->time_events(d.simulation.options().t0, d.simulation.options().t_end);
      if (starts.empty()) throw SettingError("role 'plateaus': '" + plateaus + "' is no part with time events");
      for (std::size_t p = 0; p < starts.size(); ++p) {
        const double t_next = p + 1 < starts.size() ? starts[p + 1] : d.simulation.time() + 1.0;
        double value = std::nan("");
        for (std::size_t k = 0; k < t.size(); ++k)
          if (t[k] < t_next - 1e-9 && t[k] >= starts[p]) value = l[k];
        f.push_back({"lambda_O2_plateau_end_" + std::to_string(p), value});
      }
    });
  }

  if (role(roles, "hydrogen.current")) {
    const std::string current = one(roles, "hydrogen.current");
    add_needs(b, {current});
    b.figures.push_back([current](const RunData& d, Figures& f) {
      // H2 consumed by the reaction: n M_H2 / (2F) int I_st dt.
      namespace b1 = fuelcell::pukrushpan2004;
      const double charge = trapezoid(d.recorder.times(), d.recorder.column(current));
      f.push_back({"hydrogen_consumed_kg", b1::n_cells * gas::kMolarMass[gas::H2] / (2.0 * gas::F_faraday) * charge});
    });
  }

  if (role(roles, "cost")) {
    const std::string cost = one(roles, "cost");
    const double from = role(roles, "cost.from_s") ? number_of(roles, "cost.from_s") : -INFINITY;
    add_needs(b, {cost});
    b.figures.push_back([cost, from](const RunData& d, Figures& f) {
      const auto& t = d.recorder.times();
      const auto c = d.recorder.column(cost);
      double at_from = 0;
      for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] <= from + 1e-9) at_from = c[k];
      f.push_back({"lambda_cost", c.back() - at_from});
    });
  }

  const auto e_in = labelled(roles, "energy.in."), e_out = labelled(roles, "energy.out.");
  const auto e_stored = labelled(roles, "energy.stored.");
  if (!e_in.empty() || !e_out.empty()) {
    for (const auto* group : {&e_out, &e_in, &e_stored})
      for (const auto& [label, names] : *group) add_needs(b, names);
    b.figures.push_back([e_in, e_out, e_stored](const RunData& d, Figures& f) {
      const auto& t = d.recorder.times();
      double in = 0, out = 0, stored = 0;
      for (const auto& [label, names] : e_out) {
        const double e = trapezoid(t, summed(d.recorder, names));
        f.push_back({"energy_" + label + "_J", e});
        out += e;
      }
      for (const auto& [label, names] : e_in) {
        const double e = trapezoid(t, summed(d.recorder, names));
        f.push_back({"energy_" + label + "_J", e});
        in += e;
      }
      for (const auto& [label, names] : e_stored) {
        const auto s = summed(d.recorder, names);
        stored += s.back() - s.front();
      }
      f.push_back({"energy_balance_rel_error", std::abs(in - out - stored) / std::max(1.0, out)});
    });
  }

  if (role(roles, "soc")) {
    const std::string soc = one(roles, "soc");
    const std::string estimate = role(roles, "soc.estimate") ? one(roles, "soc.estimate") : "";
    add_needs(b, {soc});
    if (!estimate.empty()) add_needs(b, {estimate});
    b.figures.push_back([soc, estimate](const RunData& d, Figures& f) {
      const auto& t = d.recorder.times();
      const auto s = d.recorder.column(soc);
      f.push_back({"soc_start", s.front()});
      f.push_back({"soc_final", s.back()});
      if (estimate.empty()) return;
      const auto e = d.recorder.column(estimate);
      f.push_back({"ekf_soc_final", e.back()});
      double worst = 0;  // after the first 10 % of the run (the filter's convergence)
      for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] >= t.front() + 0.1 * (t.back() - t.front())) worst = std::max(worst, std::abs(s[k] - e[k]));
      f.push_back({"ekf_soc_error_max", worst});
    });
  }

  if (role(roles, "discharge.current")) {
    const std::string current = one(roles, "discharge.current");
    const std::string voltage = role(roles, "discharge.voltage") ? one(roles, "discharge.voltage") : "";
    add_needs(b, {current});
    if (!voltage.empty()) add_needs(b, {voltage});
    b.figures.push_back([current, voltage](const RunData& d, Figures& f) {
      // C, trapezoid over the outputs (exact at constant current).
      f.push_back({"capacity_Ah", trapezoid(d.recorder.times(), d.recorder.column(current)) / 3600.0});
      if (!voltage.empty()) {
        const auto v = d.recorder.column(voltage);
        f.push_back({"v_start_V", v.front()});
        f.push_back({"v_end_V", v.back()});
      }
      f.push_back({"t_cutoff_s", d.simulation.stop_reason().empty() ? -1.0 : d.simulation.time()});
    });
  }

  for (const auto& [name, names] : labelled(roles, "final.")) {
    const std::string column = one(roles, "final." + name);
    add_needs(b, {column});
    b.figures.push_back([name = name, column](const RunData& d, Figures& f) {
      f.push_back({name, d.recorder.column(column).back()});
    });
  }

  for (const auto& [name, names] : labelled(roles, "spread.")) {
    add_needs(b, names);  // names or globs
    b.figures.push_back([name = name, patterns = names](const RunData& d, Figures& f) {
      std::vector<std::vector<double>> columns;
      for (const auto& n : d.recorder.names())
        for (const auto& pattern : patterns)
          if (glob_match(pattern, n)) {
            columns.push_back(d.recorder.column(n));
            break;
          }
      if (columns.size() < 2) throw SettingError("role 'spread." + name + "' matches fewer than two columns");
      double widest = 0, last = 0;
      for (std::size_t k = 0; k < columns.front().size(); ++k) {
        double lo = INFINITY, hi = -INFINITY;
        for (const auto& c : columns) lo = std::min(lo, c[k]), hi = std::max(hi, c[k]);
        widest = std::max(widest, hi - lo);
        last = hi - lo;
      }
      f.push_back({name + "_spread_final", last});
      f.push_back({name + "_spread_max", widest});
    });
  }

  for (const auto& [name, names] : labelled(roles, "counter.")) {
    const std::string path = one(roles, "counter." + name);
    b.figures.push_back([name = name, path](const RunData& d, Figures& f) {
      const int k = d.simulation.assembly().find_discrete(path);
      if (k < 0) throw SettingError("role 'counter." + name + "': no discrete state '" + path + "'");
      f.push_back({name, d.simulation.assembly().discrete()[k]});
    });
  }
}

}  // namespace fchps
