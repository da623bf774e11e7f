#include "systems/run.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "framework/recorder.hpp"
#include "framework/text.hpp"
#include "systems/scenarios.hpp"

namespace fs = std::filesystem;

namespace fchps {

double RunOutcome::figure(const std::string& name) const {
  for (const auto& [key, value] : figures)
    if (key == name) return value;
  return std::nan("");
}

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

}  // namespace

double parse_number(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (...) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw UsageError(flag + ": '" + text + "' is not a number");
  return v;
}

long parse_integer(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (...) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw UsageError(flag + ": '" + text + "' is not a whole number");
  return v;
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

std::string json_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", ch);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string summary_json(const RunOutcome& o) {
  const SolverStats& st = o.stats;
  std::ostringstream js;
  js << "{\n"
     << "  \"scenario\": \"" << json_escape(o.scenario) << "\",\n"
     << "  \"status\": \"" << o.status << "\",\n"
     << "  \"message\": \"" << json_escape(o.message) << "\",\n"
     << "  \"stop_reason\": \"" << json_escape(o.stop_reason) << "\",\n"
     << "  \"version\": \"" << json_escape(code_version()) << "\",\n"
     << "  \"t_end\": " << json_number(o.t_end) << ",\n"
     << "  \"t_reached\": " << json_number(o.t_reached) << ",\n"
     << "  \"wall_time_s\": " << json_number(st.wall_time_s) << ",\n"
     << "  \"residual_time_s\": " << json_number(st.residual_time_s) << ",\n"
     << "  \"jacobian_time_s\": " << json_number(st.jacobian_time_s) << ",\n"
     << "  \"linear_setup_time_s\": " << json_number(st.linear_setup_time_s) << ",\n"
     << "  \"steps\": " << st.steps << ",\n"
     << "  \"residual_evals\": " << st.residual_evals << ",\n"
     << "  \"jacobian_evals\": " << st.jacobian_evals << ",\n"
     << "  \"nonlinear_iterations\": " << st.nonlinear_iterations << ",\n"
     << "  \"error_test_failures\": " << st.error_test_failures << ",\n"
     << "  \"convergence_failures\": " << st.convergence_failures << ",\n"
     << "  \"klu_analyses\": " << st.klu_analyses << ",\n"
     << "  \"klu_factorizations\": " << st.klu_factorizations << ",\n"
     << "  \"klu_refactorizations\": " << st.klu_refactorizations << ",\n"
     << "  \"reinits\": " << st.reinits << ",\n"
     << "  \"events\": " << st.events << ",\n"
     << "  \"unknowns\": " << o.unknowns << ",\n"
     << "  \"differential\": " << o.differential << ",\n"
     << "  \"jacobian_nonzeros\": " << o.jacobian_nonzeros << ",\n"
     << "  \"components\": " << o.components << ",\n"
     << "  \"recorded\": " << o.recorded;
  for (const auto& [key, value] : o.figures) js << ",\n  \"" << json_escape(key) << "\": " << json_number(value);
  js << "\n}\n";
  return js.str();
}

}  // namespace fchps
