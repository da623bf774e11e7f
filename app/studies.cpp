#include "fchps/app/studies.hpp"

#include "fchps/app/files.hpp"

#include "fchps/components/battery/spm.hpp"
#include "fchps/framework/install_paths.hpp"
#include "fchps/framework/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace fchps {

namespace {

// Table 2's parameters in the paper's order are the filter model's (battery::kTable2Names,
// also the suffixes of the sensitivity figures); their scenario keys, in that order:
const char* const kErrorKeys[battery::kTable2Count] = {"model_error.c_smax_p", "model_error.c_smax_n",
                                                       "model_error.D_s_n",    "model_error.a_s_p",
                                                       "model_error.a_s_n",    "model_error.area"};
using battery::kTable2Names;
const int kVariations[] = {-20, -10, 10, 20};  // percent

// The paper's Table 2, "% on SOC mean square error", in its row order
// (6 parameters x 4 variations, then the c_smax,p + c_smax,n worst case).
const double kPaperTable2[25] = {1.1e-1,  4.32e-2, 3.86e-2, 7.36e-1, 1.75e-1, 7.87e-2, 6.44e-2, 1.16e-1, 6.11e-3,
                                 2.77e-3, 2.51e-3, 5.65e-3, 4.85e-2, 2.15e-2, 1.17e-2, 3.18e-2, 1.71e-1, 8.12e-2,
                                 6.83e-2, 1.01e-1, 2.89e-2, 1.22e-2, 1.02e-2, 1.99e-2, 8.89e-1};

std::string percent(int v) {
  std::string out = v > 0 ? "+" : "";
  out += std::to_string(v);
  out += '%';
  return out;
}
// Ids: c_smax_p_m20, c_smax_p_p20_c_smax_n_m20.
std::string variation_id(const std::string& name, int v) {
  return name + (v < 0 ? "_m" : "_p") + std::to_string(std::abs(v));
}

SweepItem robustness_item(const std::string& scenario, const KeyValues& base, const std::string& id,
                          const json& tags, const KeyValues& errors) {
  SweepItem it{id, scenario, base, 0, tags};
  it.sets.emplace_back("addon.nominal_shadow", "true");
  for (const auto& kv : errors) it.sets.push_back(kv);
  return it;
}

}  // namespace

Manifest plan_robustness(const std::string& scenario, const KeyValues& base) {
  // The study sets these itself; a base value would perturb the nominal filter too.
  for (const auto& [key, value] : base)
    if (key.rfind("model_error.", 0) == 0 || key.rfind("addon.", 0) == 0)
      throw UsageError("robustness: --set " + key + " is the study's own knob (each row sets it); leave it out");
  Manifest m{"robustness", code_version(), json::object(), {}};
  m.meta = {{"scenario", scenario},
            {"metric", "soc_estimate_mse_pct2: (100/T) * 100 * int (soc_nominal - soc_perturbed)^2 dt, in (SOC %)^2"},
            {"protocol", "the perturbed filter in the loop, a nominal filter on the same measurements (eq. 27)"}};
  // The nominal run also carries the filter's AD sensitivities: Table 2 to first order.
  m.items.push_back(robustness_item(scenario, base, "nominal", {{"parameter", "nominal"}, {"variation", "0%"}},
                                    {{"addon.soc_sensitivity", "true"}}));
  for (int p = 0; p < battery::kTable2Count; ++p)
    for (int v : kVariations)
      m.items.push_back(robustness_item(scenario, base, variation_id(kTable2Names[p], v),
                                        {{"parameter", kTable2Names[p]}, {"variation", percent(v)}},
                                        {{kErrorKeys[p], exact_text(v / 100.0)}}));
  for (int vp : {-20, 20})
    for (int vn : {-20, 20})
      m.items.push_back(robustness_item(
          scenario, base, variation_id("c_smax_p", vp) + variation_id("_c_smax_n", vn),
          {{"parameter", "c_smax_p+c_smax_n"}, {"variation", percent(vp) + " / " + percent(vn)}},
          {{"model_error.c_smax_p", exact_text(vp / 100.0)}, {"model_error.c_smax_n", exact_text(vn / 100.0)}}));
  return m;
}

Vary parse_vary(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw UsageError("--vary expects key=v1,v2,... , got '" + text + "'");
  Vary v{text.substr(0, eq), {}};
  std::stringstream values(text.substr(eq + 1));
  for (std::string item; std::getline(values, item, ',');) {
    if (item.empty()) throw UsageError("--vary " + text + ": an empty value");
    v.values.push_back(item);
  }
  return v;
}

Manifest plan_grid(const std::string& scenario, const KeyValues& base, const std::vector<Vary>& vary, int seeds) {
  if (vary.empty()) throw UsageError("sweep plan grid: give at least one --vary key=v1,v2,...");
  if (seeds < 1) throw UsageError("--seeds must be at least 1");
  Manifest m{"grid", code_version(), {{"scenario", scenario}}, {}};
  std::vector<std::size_t> index(vary.size(), 0);
  std::set<std::string> ids;
  for (;;) {
    for (int seed = 1; seed <= seeds; ++seed) {
      SweepItem it{"", scenario, base, static_cast<std::uint64_t>(seeds > 1 ? seed : 0), json::object()};
      std::string id;
      for (std::size_t k = 0; k < vary.size(); ++k) {
        const std::string& value = vary[k].values[index[k]];
        it.sets.emplace_back(vary[k].key, value);
        it.tags[vary[k].key] = value;
        id += (id.empty() ? "" : "_") + vary[k].key + "=" + value;
      }
      if (seeds > 1) {
        it.sets.emplace_back("noise.seed", std::to_string(seed));
        id += "_seed" + std::to_string(seed);
      }
      it.id = stable_id(id);
      if (!ids.insert(it.id).second) throw UsageError("sweep plan grid: two points share the id '" + it.id + "'");
      m.items.push_back(std::move(it));
    }
    std::size_t k = vary.size();
    while (k > 0 && ++index[k - 1] == vary[k - 1].values.size()) index[--k] = 0;
    if (k == 0) break;
  }
  return m;
}

Manifest plan_study(const std::string& study, const std::string& scenario, const KeyValues& base,
                    const std::vector<Vary>& vary, int seeds) {
  if (study == "robustness") {
    if (!vary.empty()) throw UsageError("sweep plan robustness: --vary is for the grid study");
    return plan_robustness(scenario.empty() ? "sim1" : scenario, base);
  }
  if (study == "grid") {
    if (scenario.empty()) throw UsageError("sweep plan grid: give --scenario NAME");
    return plan_grid(scenario, base, vary, seeds);
  }
  throw UsageError("unknown study '" + study + "' (known: robustness, grid)");
}

std::vector<RobustnessRow> robustness_table(const Manifest& m, const MergeReport& merged,
                                            std::vector<RobustnessRow>* combinations) {
  auto figure = [](const json& row, const char* key) {
    const json f = row.value("figures", json::object());
    return f.contains(key) && f[key].is_number() ? f[key].get<double>() : std::nan("");
  };
  auto row_of = [&](const std::string& id) -> const json* {
    for (std::size_t k = 0; k < m.items.size(); ++k)
      if (m.items[k].id == id) return &merged.rows[k];
    return nullptr;
  };
  auto make = [&](const std::string& parameter, const std::string& variation, double paper, const json* row) {
    RobustnessRow r{parameter, variation, paper, std::nan(""), std::nan(""), std::nan(""), "missing"};
    if (row) {
      r.status = row->value("status", "missing");
      r.e_pct2 = figure(*row, "soc_estimate_mse_pct2");
      r.integral_s = figure(*row, "soc_estimate_mse_integral_s");
      r.max_difference = figure(*row, "soc_estimate_max_difference");
    }
    return r;
  };
  // First order from the nominal row's sensitivities (NaN where they are missing).
  const json* nominal = row_of("nominal");
  auto msq = [&](const std::string& p) {
    return nominal ? figure(*nominal, ("soc_sensitivity_msq_" + p).c_str()) : std::nan("");
  };
  const double cross = nominal ? figure(*nominal, "soc_sensitivity_cross_c_smax_p_c_smax_n") : std::nan("");
  std::vector<RobustnessRow> table;
  for (int p = 0; p < battery::kTable2Count; ++p)
    for (std::size_t k = 0; k < std::size(kVariations); ++k) {
      const int v = kVariations[k];
      table.push_back(make(kTable2Names[p], percent(v), kPaperTable2[p * 4 + k],
                           row_of(variation_id(kTable2Names[p], v))));
      // The lanes are d/d ln p and the row sets p (1 + delta): the step in ln p is ln(1 + delta).
      const double step = std::log1p(v / 100.0);
      table.back().first_order_pct2 = step * step * msq(kTable2Names[p]);
    }
  // The last row: c_smax,p and c_smax,n wrong together, the worst of the four +-20 % combinations.
  RobustnessRow worst = make("c_smax_p+c_smax_n", "", kPaperTable2[24], nullptr);
  for (int vp : {-20, 20})
    for (int vn : {-20, 20}) {
      RobustnessRow r = make("c_smax_p+c_smax_n", percent(vp) + " / " + percent(vn), kPaperTable2[24],
                             row_of(variation_id("c_smax_p", vp) + variation_id("_c_smax_n", vn)));
      const double dp = std::log1p(vp / 100.0), dn = std::log1p(vn / 100.0);
      r.first_order_pct2 = dp * dp * msq("c_smax_p") + 2 * dp * dn * cross + dn * dn * msq("c_smax_n");
      if (combinations) combinations->push_back(r);
      if (worst.variation.empty() || r.status != "ok" || (worst.status == "ok" && r.e_pct2 > worst.e_pct2)) worst = r;
    }
  table.push_back(worst);
  table.push_back(make("nominal", "0%", std::nan(""), row_of("nominal")));
  return table;
}

namespace {

std::string sci(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s << std::scientific << std::setprecision(3) << v;
  return s.str();
}

void write_robustness_report(const std::string& manifest_path, const Manifest& m, const MergeReport& merged,
                             std::ostream& log) {
  std::vector<RobustnessRow> combinations;
  const auto table = robustness_table(m, merged, &combinations);
  const std::string stem = sweep_stem(manifest_path);
  {
    std::ostringstream csv;
    csv << "parameter,variation,e_pct2,paper_e_pct2,ratio_to_paper,integral_s,max_difference,first_order_pct2,status\n";
    for (const auto& r : table)
      csv << r.parameter << "," << r.variation << "," << json_number(r.e_pct2) << "," << json_number(r.paper_e_pct2)
          << "," << json_number(r.e_pct2 / r.paper_e_pct2) << "," << json_number(r.integral_s) << ","
          << json_number(r.max_difference) << "," << json_number(r.first_order_pct2) << "," << r.status << "\n";
    write_file_atomically(stem + "-table.csv", csv.str());
  }
  std::ostringstream md;
  md << "# Robustness of the SOC filter (Table 2)\n\n"
     << "Scenario `" << m.meta.value("scenario", "?") << "`, code " << m.version << ". "
     << "The perturbed filter runs in the loop; a nominal filter runs beside it on the same measurements. "
     << "ē% = (1/T) ∫ (100 (SÔC_nom − SÔC_par))² dt, in (SOC %)², eq. (27) as a mean over the run. "
     << "First order (AD): ln²(1 + δ) (1/T) ∫ (100 ∂SÔC/∂ln p)² dt from the nominal run's sensitivities, exact "
     << "derivatives of the filter's recursion at fixed measurements (the loop's feedback cancels to first order "
     << "in a difference of two filters on the same measurements).\n\n"
     << "| parameter | variation | ē% ours | first order (AD) | ē% paper | ours / paper | max \\|ΔSOC\\| | status |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : table)
    md << "| " << r.parameter << " | " << r.variation << " | " << sci(r.e_pct2) << " | " << sci(r.first_order_pct2)
       << " | " << sci(r.paper_e_pct2) << " | "
       << (std::isfinite(r.e_pct2 / r.paper_e_pct2) ? sci(r.e_pct2 / r.paper_e_pct2) : "") << " | "
       << sci(r.max_difference) << " | " << r.status << " |\n";
  md << "\nAll four ±20 % combinations of c_smax,p and c_smax,n (the table keeps the worst):\n\n"
     << "| c_smax,p / c_smax,n | ē% ours | first order (AD) |\n|---|---|---|\n";
  for (const auto& r : combinations)
    md << "| " << r.variation << " | " << sci(r.e_pct2) << " | " << sci(r.first_order_pct2) << " |\n";
  write_file_atomically(stem + "-table.md", md.str());
  log << "wrote " << stem << "-table.csv and " << stem << "-table.md\n";
  // The plot: Debian's python3 with matplotlib (the python3 on PATH may lack it).
  const std::string script = bundled_path("scripts/plot_robustness.py", "scripts/plot_robustness.py");
  const std::string cmd = "/usr/bin/python3 " + shell_quote(script) + " " + shell_quote(stem + "-table.csv") + " " +
                          shell_quote(stem + "-table.png");
  if (fs::exists(script) && std::system(cmd.c_str()) == 0) log << "wrote " << stem << "-table.png\n";
  else log << "robustness: no plot (needs /usr/bin/python3 with matplotlib and " << script << ")\n";
}

}  // namespace

void write_study_report(const std::string& manifest_path, const Manifest& m, const MergeReport& merged,
                        std::ostream& log) {
  if (m.study == "robustness") write_robustness_report(manifest_path, m, merged, log);
}

int merge_and_report(const std::string& manifest_path, const Manifest& m, std::ostream& out, std::ostream& err) {
  const MergeReport merged = merge_sweep(manifest_path, m);
  out << "wrote " << merged_csv_path(manifest_path) << ": " << merged.rows.size() << " rows, " << merged.failed
      << " failed, " << merged.missing << " missing\n";
  write_study_report(manifest_path, m, merged, out);
  if (merged.missing > 0) err << "fchps: " << merged.missing << " scenarios have no row of this plan yet (run their shards)\n";
  if (merged.failed > 0) err << "fchps: " << merged.failed << " scenarios failed; their rows say why\n";
  return merged.failed + merged.missing > 0 ? 1 : 0;
}

int robustness_study(const std::string& scenario, const KeyValues& sets, const std::string& out_dir, std::ostream& out,
                     std::ostream& err, const std::function<void(const std::string&)>& log) {
  const fs::path dir = out_dir.empty() ? fs::path("results/robustness") : fs::path(out_dir);
  const std::string path = (dir / "robustness.json").string();
  const Manifest planned = plan_robustness(scenario, sets);
  check_items(planned);
  // A finished plan with other settings must not be mixed with this one.
  if (fs::exists(path)) {
    const Manifest old = read_manifest(path);
    bool same = old.items.size() == planned.items.size();
    for (std::size_t k = 0; same && k < old.items.size(); ++k)
      same = old.items[k].scenario == planned.items[k].scenario && old.items[k].sets == planned.items[k].sets;
    if (!same)
      throw UsageError("robustness: " + path + " holds a plan with other settings; choose another --out or remove it");
  } else {
    write_manifest(planned, path);
  }
  const ShardReport r = run_shard(path, planned, 0, 1, log);
  out << "robustness: ran " << r.ran << ", reused " << r.skipped << ", " << r.failed << " not ok\n";
  return merge_and_report(path, planned, out, err);
}

}  // namespace fchps
