#include "systems/run.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "framework/recorder.hpp"
#include "framework/text.hpp"
#include "systems/scenarios.hpp"

namespace fs = std::filesystem;

namespace fchps {

namespace {

bool apply_solver_setting(SolverOptions& o, const std::string& key, const std::string& value) {
  if (key == "t0") o.t0 = parse_number("--set " + key, value);
  else if (key == "t_end") o.t_end = parse_number("--set " + key, value);
  else if (key == "rtol") o.rtol = parse_number("--set " + key, value);
  else if (key == "atol") o.atol = parse_number("--set " + key, value);
  else if (key == "output_interval") { o.output_interval = parse_number("--set " + key, value); o.output_times.clear(); }
  else if (key == "max_step") o.max_step = parse_number("--set " + key, value);
  else if (key == "max_steps") o.max_steps = static_cast<long>(parse_number("--set " + key, value));
  else if (key == "klu_ordering") o.klu_ordering = static_cast<int>(parse_number("--set " + key, value));
  else if (key == "reuse_klu_analysis") o.reuse_klu_analysis = parse_number("--set " + key, value) != 0;
  else if (key == "jacobian") {
    if (value == "ad") o.jacobian = JacobianMethod::AutomaticDifferentiation;
    else if (value == "fd") o.jacobian = JacobianMethod::ColoredFiniteDifferences;
    else throw UsageError("--set jacobian: expected 'ad' or 'fd', got '" + value + "'");
  } else if (key == "linear_solver") {
    if (value == "klu") o.linear_solver = LinearSolver::KLU;
    else if (value == "dense") o.linear_solver = LinearSolver::Dense;
    else if (value == "band") o.linear_solver = LinearSolver::Band;
    else throw UsageError("--set linear_solver: expected klu, dense or band, got '" + value + "'");
  } else if (key == "init") {
    if (value == "consistent") o.init = InitMode::Consistent;
    else if (value == "steady") o.init = InitMode::SteadyState;
    else if (value == "given") o.init = InitMode::Given;
    else throw UsageError("--set init: expected consistent, steady or given, got '" + value + "'");
  } else return false;
  return true;
}

bool is_setting(const Scenario& sc, const std::string& key) {
  return std::any_of(sc.settings.begin(), sc.settings.end(), [&](const ScenarioSetting& s) { return s.name == key; });
}

// Solver settings and component parameters (by path), applied after the build.
void apply_sets(const KeyValues& sets, const Scenario& sc, Component& model, SolverOptions& options) {
  for (const auto& [key, value] : sets) {
    if (is_setting(sc, key)) continue;  // used when building
    if (apply_solver_setting(options, key, value)) continue;
    try {
      Parameter& p = model.parameter(key);
      p.set(parse_number("--set " + key, value));
    } catch (const ModelError& e) {
      std::string msg = e.what();
      if (msg.rfind("unknown parameter", 0) == 0) {
        auto names = model.parameter_paths();
        names.insert(names.end(), solver_setting_keys().begin(), solver_setting_keys().end());
        for (const auto& setting : sc.settings) names.push_back(setting.name);
        const auto near = close_matches(key, names);
        msg = "--set: unknown parameter or setting '" + key + "'";
        if (!near.empty()) msg += "; did you mean " + join_names(near) + "?";
      }
      throw ModelError(msg);
    }
  }
}

// Scenario settings choose how the model is built (a named choice stands for its index).
Settings chosen_settings(const KeyValues& sets, const Scenario& sc) {
  Settings chosen;
  for (const auto& [key, value] : sets)
    for (const auto& setting : sc.settings) {
      if (setting.name != key) continue;
      const auto named = std::find(setting.names.begin(), setting.names.end(), value);
      if (named != setting.names.end()) {
        chosen[key] = static_cast<double>(named - setting.names.begin());
      } else if (!setting.names.empty() && (value.empty() || !std::isdigit(static_cast<unsigned char>(value[0])))) {
        throw UsageError("--set " + key + ": unknown choice '" + value + "' (known: " + join_names(setting.names) + ")");
      } else {
        chosen[key] = parse_number("--set " + key, value);
      }
    }
  return chosen;
}

// The whole text must convert (std::stod/stol accept a prefix and throw on none).
template <class T, class Convert>
T parse_all(const std::string& flag, const std::string& text, Convert convert, const char* what) {
  std::size_t used = 0;
  T v = 0;
  try {
    v = convert(text, &used);
  } catch (...) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw UsageError(flag + ": '" + text + "' is not " + what);
  return v;
}

}  // namespace

double parse_number(const std::string& flag, const std::string& text) {
  return parse_all<double>(flag, text, [](const std::string& s, std::size_t* n) { return std::stod(s, n); },
                           "a number");
}

long parse_integer(const std::string& flag, const std::string& text) {
  return parse_all<long>(flag, text, [](const std::string& s, std::size_t* n) { return std::stol(s, n); },
                         "a whole number");
}

std::pair<std::string, std::string> parse_set(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw UsageError("--set expects name=value, got '" + text + "'");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

std::string exact_text(double v) {
  for (int digits = 1;; ++digits) {
    std::ostringstream s;
    s.precision(digits);
    s << v;
    if (digits >= 17 || std::stod(s.str()) == v) return s.str();
  }
}

const std::vector<std::string>& solver_setting_keys() {
  static const std::vector<std::string> keys = {"t0",       "t_end", "rtol", "atol", "output_interval",
                                                "max_step", "max_steps", "klu_ordering", "jacobian", "init",
                                                "reuse_klu_analysis", "linear_solver"};
  return keys;
}

PreparedRun prepare_run(const RunRequest& request) {
  const Scenario& sc = find_scenario(request.scenario);
  PreparedRun p{&sc, nullptr, {}, chosen_settings(request.sets, sc)};
  p.model = sc.build(p.settings);
  p.options = sc.options_for(p.settings);
  apply_sets(request.sets, sc, *p.model, p.options);
  return p;
}

void check_run(const RunRequest& request) {
  try {
    auto [scenario, model, options, settings] = prepare_run(request);
    Assembly assembly(*model);
    Recorder recorder(assembly, request.record.empty() ? scenario->record : request.record, "",
                      scenario->columns ? scenario->columns(assembly) : std::vector<Recorder::Derived>{});
    Simulation sim(assembly, options);
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
}

RunOutcome run_scenario(const RunRequest& request) {
  auto [scenario, model, options, settings] = prepare_run(request);
  const Scenario& sc = *scenario;

  std::string csv;
  if (!request.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(request.out_dir, ec);
    if (ec) throw ModelError("--out: cannot create '" + request.out_dir + "': " + ec.message());
    csv = (fs::path(request.out_dir) / "results.csv").string();
  }
  Assembly assembly(*model);
  Recorder recorder(assembly, request.record.empty() ? sc.record : request.record, csv,
                    sc.columns ? sc.columns(assembly) : std::vector<Recorder::Derived>{});
  Simulation sim(assembly, options);
  sim.add_observer(&recorder);

  RunOutcome out;
  out.scenario = sc.name;
  try {
    sim.run();
  } catch (const std::exception& e) {
    out.status = "failed";
    out.message = e.what();
  }
  out.stats = sim.stats();
  out.stop_reason = sim.stop_reason();
  for (const SimulationWarning& w : sim.warnings()) {  // the components' output checks, each once
    out.warnings.push_back(w.message);
    std::cerr << "warning: " << w.message << "\n";
  }
  out.t_end = options.t_end;
  out.t_reached = sim.time();
  out.unknowns = assembly.size();
  out.differential = assembly.differential_count();
  out.jacobian_nonzeros = assembly.pattern().nnz();
  out.components = assembly.component_count();
  out.recorded = static_cast<long>(recorder.times().size());
  if (sc.summarize && !recorder.times().empty()) {
    try {
      out.figures = sc.summarize(recorder, sim, settings);
    } catch (const std::exception& e) {
      if (out.message.empty()) out.message = std::string("summary figures unavailable: ") + e.what();
    }
  }
  if (!request.out_dir.empty()) std::ofstream(fs::path(request.out_dir) / "summary.json") << summary_json(out);
  return out;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

nlohmann::ordered_json solver_stats_json(const SolverStats& st) {
  return {{"wall_time_s", st.wall_time_s},
          {"residual_time_s", st.residual_time_s},
          {"jacobian_time_s", st.jacobian_time_s},
          {"linear_setup_time_s", st.linear_setup_time_s},
          {"steps", st.steps},
          {"residual_evals", st.residual_evals},
          {"jacobian_evals", st.jacobian_evals},
          {"nonlinear_iterations", st.nonlinear_iterations},
          {"error_test_failures", st.error_test_failures},
          {"convergence_failures", st.convergence_failures},
          {"klu_analyses", st.klu_analyses},
          {"klu_factorizations", st.klu_factorizations},
          {"klu_refactorizations", st.klu_refactorizations},
          {"reinits", st.reinits},
          {"events", st.events}};
}

std::string summary_json(const RunOutcome& o) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  nlohmann::ordered_json j = {
      {"scenario", o.scenario},
      {"status", o.status},
      {"message", o.message},
      {"stop_reason", o.stop_reason},
      {"version", code_version()},
      {"t_end", number(o.t_end)},
      {"t_reached", number(o.t_reached)},
      {"unknowns", o.unknowns},
      {"differential", o.differential},
      {"jacobian_nonzeros", o.jacobian_nonzeros},
      {"components", o.components},
      {"recorded", o.recorded}};
  const nlohmann::ordered_json stats = solver_stats_json(o.stats);
  for (const auto& [key, value] : stats.items()) j[key] = value;
  for (const auto& [key, value] : o.figures) j[key] = number(value);
  j["warnings"] = o.warnings;
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace fchps
