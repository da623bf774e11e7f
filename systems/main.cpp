// fchps: the command-line program.
//   fchps list | info <scenario> | run <scenario> [--set k=v]... [--record glob]... [--out DIR]
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "framework/recorder.hpp"
#include "framework/text.hpp"
#include "systems/scenarios.hpp"

namespace fs = std::filesystem;
using namespace fchps;

namespace {

const char* kUsage = R"(fchps: acausal component models solved as one sparse DAE (IDA + KLU)

usage:
  fchps list                         known scenarios
  fchps info <scenario> [--set k=v]  components, unknowns, Jacobian non-zeros, colours
  fchps run <scenario> [options]     simulate; writes DIR/results.csv and DIR/summary.json
  fchps --help

run options:
  --set name=value   a model parameter by path (e.g. r.R=2.2) or a solver setting:
                     t0, t_end, rtol, atol, output_interval, max_step, max_steps,
                     klu_ordering (0 AMD, 1 COLAMD, 2 natural), jacobian (ad|fd),
                     init (consistent|steady|given), reuse_klu_analysis (0|1),
                     linear_solver (klu|dense|band; dense and band for comparison)
  --record pattern   variables to record (names or globs; repeatable; default per scenario)
  --out DIR          output directory (default: results/<scenario>)

exit status: 0 success, 1 the simulation failed (results up to the failure are kept),
             2 bad command line or model error
)";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double parse_number(const std::string& key, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (...) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw UsageError("--set " + key + ": '" + text + "' is not a number");
  return v;
}

const std::vector<std::string>& solver_keys() {
  static const std::vector<std::string> keys = {"t0",        "t_end",     "rtol",         "atol",
                                                "output_interval", "max_step",  "max_steps",    "klu_ordering",
                                                "jacobian",  "init",      "reuse_klu_analysis", "linear_solver"};
  return keys;
}

bool apply_solver_setting(SolverOptions& o, const std::string& key, const std::string& value) {
  if (key == "t0") o.t0 = parse_number(key, value);
  else if (key == "t_end") o.t_end = parse_number(key, value);
  else if (key == "rtol") o.rtol = parse_number(key, value);
  else if (key == "atol") o.atol = parse_number(key, value);
  else if (key == "output_interval") { o.output_interval = parse_number(key, value); o.output_times.clear(); }
  else if (key == "max_step") o.max_step = parse_number(key, value);
  else if (key == "max_steps") o.max_steps = static_cast<long>(parse_number(key, value));
  else if (key == "klu_ordering") o.klu_ordering = static_cast<int>(parse_number(key, value));
  else if (key == "reuse_klu_analysis") o.reuse_klu_analysis = parse_number(key, value) != 0;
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

struct Command {
  std::string verb, scenario, out;
  std::vector<std::pair<std::string, std::string>> sets;
  std::vector<std::string> record;
};

Command parse(int argc, char** argv) {
  Command c;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) throw UsageError("no command given");
  c.verb = args[0];
  for (std::size_t k = 1; k < args.size(); ++k) {
    const std::string& a = args[k];
    auto value = [&](const char* flag) {
      if (k + 1 >= args.size()) throw UsageError(std::string(flag) + " needs a value");
      return args[++k];
    };
    if (a == "--set") {
      const std::string kv = value("--set");
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw UsageError("--set expects name=value, got '" + kv + "'");
      c.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else if (a == "--out") {
      c.out = value("--out");
    } else if (a == "--record") {
      c.record.push_back(value("--record"));
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option '" + a + "'");
    } else if (c.scenario.empty()) {
      c.scenario = a;
    } else {
      throw UsageError("unexpected argument '" + a + "'");
    }
  }
  return c;
}

// --set keys: scenario settings choose how the model is built; solver
// settings and component parameters (by path) are applied after.
void apply_sets(const Command& c, const Scenario& sc, Component& model, SolverOptions& options) {
  for (const auto& [key, value] : c.sets) {
    if (std::any_of(sc.settings.begin(), sc.settings.end(), [&](const ScenarioSetting& s) { return s.name == key; }))
      continue;  // used when building
    if (apply_solver_setting(options, key, value)) continue;
    try {
      Parameter& p = model.parameter(key);
      p.set(parse_number(key, value));
    } catch (const ModelError& e) {
      std::string msg = e.what();
      if (msg.rfind("unknown parameter", 0) == 0) {
        auto names = model.parameter_paths();
        names.insert(names.end(), solver_keys().begin(), solver_keys().end());
        for (const auto& setting : sc.settings) names.push_back(setting.name);
        const auto near = close_matches(key, names);
        msg = "--set: unknown parameter or setting '" + key + "'";
        if (!near.empty()) msg += "; did you mean " + join_names(near) + "?";
      }
      throw ModelError(msg);
    }
  }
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
  s.precision(12);
  s << v;
  return s.str();
}

int cmd_list() {
  for (const auto& s : scenarios()) {
    std::cout << s.name << "\t" << s.description << "\n";
    for (const auto& setting : s.settings) {
      std::cout << "\t  --set " << setting.name << "=";
      if (!setting.names.empty()) std::cout << setting.names.at(static_cast<std::size_t>(setting.value));
      else std::cout << setting.value;
      std::cout << "  [" << setting.unit << "] " << setting.description << "\n";
    }
  }
  return 0;
}

// The scenario's model and options with the command line's --set applied.
struct Prepared {
  const Scenario& scenario;
  std::unique_ptr<Component> model;
  SolverOptions options;
  Settings settings;  // the scenario settings chosen with --set
};
Prepared prepare(const Command& c) {
  const Scenario& sc = find_scenario(c.scenario);
  Settings chosen;
  for (const auto& [key, value] : c.sets)
    for (const auto& setting : sc.settings) {
      if (setting.name != key) continue;
      const auto named = std::find(setting.names.begin(), setting.names.end(), value);
      if (named != setting.names.end()) {
        chosen[key] = static_cast<double>(named - setting.names.begin());
      } else if (!setting.names.empty() && (value.empty() || !(std::isdigit(static_cast<unsigned char>(value[0]))))) {
        throw UsageError("--set " + key + ": unknown choice '" + value + "' (known: " + join_names(setting.names) + ")");
      } else {
        chosen[key] = parse_number(key, value);
      }
    }
  Prepared p{sc, sc.build(chosen), sc.options_for(chosen), chosen};
  apply_sets(c, sc, *p.model, p.options);
  return p;
}

int cmd_info(const Command& c) {
  auto [sc, model, options, settings] = prepare(c);
  Assembly a(*model);
  std::cout << "scenario            " << sc.name << "  (" << sc.description << ")\n"
            << "components          " << a.component_count() << "\n"
            << "unknowns            " << a.size() << "\n"
            << "  differential      " << a.differential_count() << "\n"
            << "  algebraic         " << a.size() - a.differential_count() << "\n"
            << "jacobian non-zeros  " << a.pattern().nnz() << "  (incidence " << a.incidence().nnz() << ")\n"
            << "colours (max/comp.) " << a.max_colors() << "\n"
            << "AD sweeps/Jacobian  " << a.total_sweeps() << "  (" << kLanes << " lanes each)\n"
            << "root functions      " << a.root_count() << "\n"
            << "discrete states     " << a.discrete().size() << "\n"
            << "parameters          " << model->parameter_paths().size() << "\n";
  // Differential states by top-level part (the FCHPS: fc 9 + battery 300 + converter 1 = 310 plant states).
  std::vector<std::pair<std::string, int>> parts;
  for (const auto& u : a.unknowns()) {
    if (!u.differential) continue;
    const std::string part = u.name.substr(0, u.name.find('.'));
    auto it = std::find_if(parts.begin(), parts.end(), [&](const auto& p) { return p.first == part; });
    if (it == parts.end()) parts.emplace_back(part, 1);
    else ++it->second;
  }
  std::cout << "differential by part";
  for (const auto& [part, count] : parts) std::cout << " " << part << " " << count << ";";
  std::cout << "\n";
  return 0;
}

int cmd_run(const Command& c) {
  auto [sc, model, options, settings] = prepare(c);
  const fs::path out = c.out.empty() ? fs::path("results") / sc.name : fs::path(c.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw ModelError("--out: cannot create '" + out.string() + "': " + ec.message());

  Assembly assembly(*model);
  Recorder recorder(assembly, c.record.empty() ? sc.record : c.record, (out / "results.csv").string(),
                    sc.columns ? sc.columns(assembly) : std::vector<Recorder::Derived>{});
  Simulation sim(assembly, options);
  sim.add_observer(&recorder);
  std::string status = "ok", message;
  try {
    sim.run();
  } catch (const std::exception& e) {
    status = "failed";
    message = e.what();
  }
  const SolverStats st = sim.stats();
  std::vector<std::pair<std::string, double>> extra;
  if (sc.summarize && !recorder.times().empty()) {
    try {
      extra = sc.summarize(recorder, sim, settings);
    } catch (const std::exception& e) {
      std::cerr << "fchps: summary figures unavailable: " << e.what() << "\n";
    }
  }
  std::ofstream js(out / "summary.json");
  js << "{\n"
     << "  \"scenario\": \"" << json_escape(sc.name) << "\",\n"
     << "  \"status\": \"" << status << "\",\n"
     << "  \"message\": \"" << json_escape(message) << "\",\n"
     << "  \"stop_reason\": \"" << json_escape(sim.stop_reason()) << "\",\n"
     << "  \"t_end\": " << json_number(options.t_end) << ",\n"
     << "  \"t_reached\": " << json_number(sim.time()) << ",\n"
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
     << "  \"unknowns\": " << assembly.size() << ",\n"
     << "  \"differential\": " << assembly.differential_count() << ",\n"
     << "  \"jacobian_nonzeros\": " << assembly.pattern().nnz() << ",\n"
     << "  \"components\": " << assembly.component_count() << ",\n"
     << "  \"recorded\": " << recorder.times().size();
  for (const auto& [key, value] : extra) js << ",\n  \"" << json_escape(key) << "\": " << json_number(value);
  js << "\n}\n";
  js.close();
  if (!sim.stop_reason().empty()) std::cout << "stopped: " << sim.stop_reason() << "\n";
  for (const auto& [key, value] : extra) std::cout << key << " = " << value << "\n";
  std::cout << sc.name << ": " << status << ", t = " << sim.time() << " s, " << st.steps << " steps, "
            << st.residual_evals << " residuals, " << st.jacobian_evals << " Jacobians, " << st.wall_time_s * 1e3
            << " ms; wrote " << (out / "results.csv").string() << " and " << (out / "summary.json").string() << "\n";
  if (status != "ok") {
    std::cerr << "fchps: simulation failed: " << message << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
                      std::strcmp(argv[1], "help") == 0)) {
      std::cout << kUsage;
      return 0;
    }
    const Command c = parse(argc, argv);
    if (c.verb == "list") return cmd_list();
    if (c.verb == "info" || c.verb == "run") {
      if (c.scenario.empty()) throw UsageError(c.verb + " needs a scenario name (see 'fchps list')");
      return c.verb == "info" ? cmd_info(c) : cmd_run(c);
    }
    throw UsageError("unknown command '" + c.verb + "'");
  } catch (const UsageError& e) {
    std::cerr << "fchps: " << e.what() << "\n\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fchps: " << e.what() << "\n";
    return 2;
  }
}
