#include "fchps/app/run.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "fchps/app/files.hpp"
#include "fchps/app/input_file.hpp"
#include "fchps/app/model_file.hpp"
#include "fchps/framework/install_paths.hpp"
#include "fchps/framework/recorder.hpp"
#include "fchps/framework/solver_settings.hpp"
#include "fchps/framework/text.hpp"
#include "fchps/systems/addons.hpp"
#include "fchps/systems/library.hpp"

namespace fs = std::filesystem;

namespace fchps {

// ---------------------------------------------------------------- targets
const char* Target::kind_name() const {
  switch (kind) {
    case Kind::Scenario: return "scenario";
    case Kind::Model: return "model";
    case Kind::System: break;
  }
  return "system";
}

std::string scenario_dir() {
  if (const char* dir = std::getenv("FCHPS_SCENARIO_DIR")) return dir;
  return bundled_path("scenarios", "systems/scenarios");
}

std::string model_dir() {
  if (const char* dir = std::getenv("FCHPS_MODEL_DIR")) return dir;
  return bundled_path("models", "systems/models");
}

namespace {

std::vector<std::string> toml_files(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".toml" && entry.is_regular_file(ec)) files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// A scenario file's system and description; a broken file still lists, and fails with its message when used.
Target scenario_target(const std::string& path) {
  Target t{Target::Kind::Scenario, fs::path(path).stem().string(), path, "", ""};
  try {
    const InputFile f = InputFile::load(path);
    t.system = f.text("scenario.system", "");
    t.description = f.text("scenario.description", "");
  } catch (const std::exception& e) {
    t.description = std::string("(invalid) ") + e.what();
  }
  return t;
}

Target model_target(const std::string& path) {
  Target t{Target::Kind::Model, fs::path(path).stem().string(), path, "", ""};
  try {
    t.description = InputFile::load(path).text("model.description", "");
  } catch (const std::exception& e) {
    t.description = std::string("(invalid) ") + e.what();
  }
  return t;
}

Target system_target(const SystemType& s) { return {Target::Kind::System, s.name, "", s.name, s.help}; }

bool is_path(const std::string& name) {
  return name.find('/') != std::string::npos || fs::path(name).extension() == ".toml";
}

}  // namespace

std::vector<Target> list_targets() {
  std::vector<Target> out;
  for (const auto& path : toml_files(scenario_dir())) out.push_back(scenario_target(path));
  for (const auto& path : toml_files(model_dir())) out.push_back(model_target(path));
  for (const auto& s : system_library().systems()) out.push_back(system_target(s));
  return out;
}

Target find_target(const std::string& name) {
  if (is_path(name)) {
    if (!fs::is_regular_file(name)) throw UsageError("no such file '" + name + "'");
    return is_model_file(name) ? model_target(name) : scenario_target(name);
  }
  // In list_targets()'s order (regular files named <name>.toml, then the
  // systems), without reading every file: a run starts in a few milliseconds.
  for (const auto& [dir, file_target] : {std::pair{scenario_dir(), &scenario_target}, {model_dir(), &model_target}}) {
    const fs::path path = fs::path(dir) / (name + ".toml");
    std::error_code ec;
    if (!name.empty() && !dir.empty() && fs::is_regular_file(path, ec)) return file_target(path.string());
  }
  for (const auto& s : system_library().systems())
    if (s.name == name) return system_target(s);
  std::vector<std::string> names;
  for (const Target& t : list_targets()) names.push_back(t.name);
  std::string message = "unknown scenario, model or system '" + name + "'";
  const auto near = close_matches(name, names);
  message += near.empty() ? " (see fchps list)" : "; did you mean " + join_names(near) + "?";
  throw UsageError(message);
}

// ---------------------------------------------------------------- preparing a run
namespace {

// A parameter's value as given, set with its bounds checked; errors name the origin.
void apply_parameter(Parameter& p, const Given& g, const std::string& key) {
  double x = 0;
  if (const auto* t = std::get_if<std::string>(&g.value); t && g.text) {
    if (!parse_double(*t, x)) throw SettingError(g.origin + ": '" + key + "' = '" + *t + "' is not a number");
  } else if (const double* d = std::get_if<double>(&g.value)) {
    x = *d;
  } else {
    throw SettingError(g.origin + ": '" + key + "' must be a number");
  }
  try {
    p.set(x);
  } catch (const ModelError& e) {
    throw SettingError(g.origin + ": " + e.what());
  }
}

// What to say about a key that names no setting or parameter: a parameter
// of that component in another unit, or without its unit, is named.
std::string unit_hint(const Component& model, const std::string& key) {
  const auto dot = key.rfind('.');
  if (dot == std::string::npos) return "";
  const std::string owner = key.substr(0, dot) + ".", last = key.substr(dot + 1);
  const Parameter* best = nullptr;  // the longest parameter name the key starts with
  for (const auto& k : model.parameter_keys()) {
    if (k.rfind(owner, 0) != 0 || k.find('.', owner.size()) != std::string::npos) continue;
    const Parameter* p = model.parameter_by_key(k);
    const bool named = last == p->name() || last.rfind(p->name() + "_", 0) == 0;
    if (named && (!best || p->name().size() > best->name().size())) best = p;
  }
  if (!best || last == best->key()) return "";
  const std::string unit = best->unit() == "1" ? "dimensionless" : "in " + best->unit();
  return "; the parameter " + best->name() + " of '" + key.substr(0, dot) + "' is " + unit + ": write " +
         owner + best->key();
}

// The nearest known keys; a parameter also matches by its plain path ("r.R"
// for r.R_Ohm), so a name written without its unit or misspelt is found.
std::vector<std::string> nearest_keys(const std::string& key, const Component& model,
                                      const std::vector<std::string>& known) {
  std::vector<std::string> candidates = known, shown = known;
  for (const auto& k : model.parameter_keys()) {
    candidates.push_back(model.parameter_by_key(k)->path().substr(model.path().empty() ? 0 : model.path().size() + 1));
    shown.push_back(k);
  }
  std::vector<std::string> out;
  for (const auto& near : close_matches(key, candidates, 6)) {
    const auto at = std::find(candidates.begin(), candidates.end(), near) - candidates.begin();
    if (std::find(out.begin(), out.end(), shown[at]) == out.end()) out.push_back(shown[at]);
  }
  if (out.size() > 3) out.resize(3);
  return out;
}

void reject_unknown(const GivenValues& given, const Component& model, const std::vector<std::string>& known,
                    const std::string& owner) {
  std::string message;
  for (const auto& key : given.unused()) {
    if (!message.empty()) message += "\n";
    const std::string shown = key.size() > 200 ? key.substr(0, 200) + "..." : key;
    message += given.peek(key)->origin + ": unknown key '" + shown + "' for " + owner;
    const std::string hint = key.size() > 200 ? "" : unit_hint(model, key);
    if (!hint.empty()) {
      message += hint;
    } else if (key.size() <= 200) {
      const auto near = nearest_keys(key, model, known);
      if (!near.empty()) message += "; did you mean " + join_names(near) + "?";
    }
  }
  if (!message.empty()) throw SettingError(message);
}

const Fields<RunLimits>& limit_fields() {
  static const Fields<RunLimits> fields = [] {
    Fields<RunLimits> f;
    f.integer("max_rows", &RunLimits::max_rows, 1, 1000000000L, "most output rows a run may write (a guard)")
        .integer("max_events", &RunLimits::max_events, 1, 10000000000L,
                 "most sample and time events a run may plan (a guard)");
    return f;
  }();
  return fields;
}

// What the options and the components plan, against the limits: a run that
// would write more rows or handle more events than allowed is refused now,
// with the numbers and how to raise the limit.
void check_limits(const PreparedRun& p) {
  const SolverOptions& o = p.build.options;
  const double span = o.t_end - o.t0;
  const double rows = !o.output_times.empty() ? double(o.output_times.size())
                      : o.output_interval > 0 ? span / o.output_interval + 1.0
                                              : 101.0;
  if (rows > double(p.limits.max_rows)) {
    std::ostringstream msg;
    msg << p.given.origin("run.output_interval_s") << ": the run would write " << number_text(std::ceil(rows))
        << " rows (" << number_text(span) << " s every run.output_interval_s = " << number_text(o.output_interval)
        << " s), more than run.max_rows = " << p.limits.max_rows
        << "; choose a longer output interval, or raise the limit with --set run.max_rows=N";
    throw UsageError(msg.str());
  }
  double events = 0, most = 0;
  std::string busiest;
  p.build.model->visit([&](const Component& c) {
    const auto* a = dynamic_cast<const AtomicComponent*>(&c);
    if (!a) return;
    double n = a->time_events(o.t0, o.t_end).size();
    if (a->sample_period() > 0) n += span / a->sample_period();
    events += n;
    if (n > most) most = n, busiest = a->path();
  });
  if (events > double(p.limits.max_events)) {
    std::ostringstream msg;
    msg << "the run would handle " << number_text(std::ceil(events)) << " sample and time events over "
        << number_text(span) << " s (most from '" << busiest << "': " << number_text(std::ceil(most))
        << "), more than run.max_events = " << p.limits.max_events
        << "; check the sample times and run.t_end_s, or raise the limit with --set run.max_events=N";
    throw UsageError(msg.str());
  }
}

std::vector<SettingRow> parameter_rows(const Component& model, const GivenValues& given) {
  std::vector<SettingRow> rows;
  for (const auto& key : model.parameter_keys()) {
    const Parameter* p = model.parameter_by_key(key);
    SettingSpec spec{key, p->unit(), p->description(), SettingKind::Real, {}, {}, 0};
    rows.push_back({spec, number_text(p->value()), given.origin(key)});
  }
  return rows;
}

}  // namespace

PreparedRun prepare_run(const RunRequest& request) {
  PreparedRun p{find_target(request.scenario), {}, {}, {}, {}};
  const Target& t = p.target;
  std::string owner;
  try {
    if (t.kind == Target::Kind::Scenario) {
      const InputFile f = InputFile::load(t.path);
      const std::string system = f.text("scenario.system", "");
      f.text("scenario.description", "");
      if (system.empty()) {
        // At the [scenario] table if there is one, else at the top: a file that is neither kind.
        const int line = std::max(f.line("scenario"), 1);
        throw SettingError(t.path + ":" + std::to_string(line) +
                           ": names no system ([scenario] system = \"...\") and is no model file (no [model] table)");
      }
      if (!system_library().find(system)) {
        const int line = f.line("scenario.system");
        try {
          system_library().at(system);
        } catch (const SettingError& e) {
          throw SettingError(t.path + ":" + std::to_string(line) + ": " + e.what());
        }
      }
      p.target.system = system;
      f.give_to(p.given);
    } else if (t.kind == Target::Kind::Model) {
      give_model_file(t.path, p.given);
    }
    for (const auto& [key, value] : request.sets)
      p.given.give_text(key, value, "--set " + (key.size() > 100 ? key.substr(0, 100) + "..." : key));

    std::vector<std::string> known;
    if (t.kind == Target::Kind::Model) {
      p.build = build_model_file(t.path, p.given);
      owner = "model '" + t.path + "'";
    } else {
      const SystemType& sys = system_library().at(p.target.system);
      p.build = sys.build(p.given);
      for (const auto& s : sys.settings) known.push_back(s.key);
      owner = "system '" + sys.name + "'";
    }
    attach_addons(p.build, p.given);
    read_solver_settings(p.given, p.build.options);
    limit_fields().read(p.given, p.limits, "run.");

    // What is left are parameters by key, or mistakes.
    Component& model = *p.build.model;
    for (const auto& key : p.given.unused())
      if (Parameter* param = model.parameter_by_key(key)) {
        apply_parameter(*param, *p.given.peek(key), key);
        p.given.use(key);
      }
    for (const auto& k : model.parameter_keys()) known.push_back(k);
    for (const auto& s : solver_fields().specs("run.")) known.push_back(s.key);
    for (const auto& s : limit_fields().specs("run.")) known.push_back(s.key);
    for (const auto& s : addon_specs()) known.push_back(s.key);
    reject_unknown(p.given, model, known, owner);
    for (const auto& check : p.build.start_checks) check(model, p.given);
  } catch (const SettingError& e) {
    throw UsageError(e.what());
  }

  p.settings = p.build.settings;
  const auto params = parameter_rows(*p.build.model, p.given);
  for (const auto& row : params)
    if (std::none_of(p.settings.begin(), p.settings.end(), [&](const SettingRow& s) { return s.spec.key == row.spec.key; }))
      p.settings.push_back(row);
  const auto run = solver_fields().rows(p.build.options, p.given, "run.");
  p.settings.insert(p.settings.end(), run.begin(), run.end());
  const auto limits = limit_fields().rows(p.limits, p.given, "run.");
  p.settings.insert(p.settings.end(), limits.begin(), limits.end());
  check_limits(p);

  p.record = request.record.empty() ? p.build.record : request.record;
  for (const auto& need : p.build.needs)
    if (std::find(p.record.begin(), p.record.end(), need) == p.record.end()) p.record.push_back(need);
  return p;
}

Assembly assemble(const PreparedRun& p) {
  try {
    return Assembly(*p.build.model);
  } catch (const ModelError& e) {
    if (p.target.kind == Target::Kind::Model) throw ModelError(p.target.path + ": " + e.what());
    throw;
  }
}

std::unique_ptr<Recorder> make_recorder(const PreparedRun& p, const Assembly& assembly, const std::string& csv) {
  auto derived = p.build.derived ? p.build.derived(assembly) : std::vector<Recorder::Derived>{};
  std::vector<std::string> patterns;  // the derived columns the recorder adds itself
  for (const auto& name : p.record)
    if (std::none_of(derived.begin(), derived.end(), [&](const Recorder::Derived& d) { return d.name == name; }))
      patterns.push_back(name);
  try {
    return std::make_unique<Recorder>(assembly, patterns, csv, std::move(derived));
  } catch (const ModelError& e) {
    // A name that matches nothing: where it was written (a model file's
    // model.record, or the command line's --record).
    const bool own = p.record.size() >= p.build.record.size() &&
                     std::equal(p.build.record.begin(), p.build.record.end(), p.record.begin());
    if (!own) throw ModelError(std::string("--record: ") + e.what());
    if (p.target.kind == Target::Kind::Model)
      throw ModelError(p.target.path + ":" + std::to_string(std::max(InputFile::load(p.target.path).line("model.record"), 1)) +
                       ": " + e.what());
    throw;
  }
}

void check_run(const RunRequest& request) {
  try {
    PreparedRun p = prepare_run(request);
    Assembly assembly = assemble(p);
    make_recorder(p, assembly, "");
    Simulation sim(assembly, p.build.options);
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
}

namespace {

std::string running_summary(const PreparedRun& p) {
  nlohmann::ordered_json j = {{"scenario", p.target.name},
                              {"system", p.target.kind == Target::Kind::Model ? p.target.path : p.target.system},
                              {"status", "running"},
                              {"message", "the run has not ended (or was killed): results.csv may be incomplete"},
                              {"version", code_version()},
                              {"pid", static_cast<long>(getpid())}};
  return j.dump(2) + "\n";
}

}  // namespace

RunOutcome run_scenario(const RunRequest& request) {
  // Every check first: a refused run leaves an earlier run's files as they were.
  PreparedRun p = prepare_run(request);
  Assembly assembly = assemble(p);
  const auto recorder_ptr = make_recorder(p, assembly, "");
  Recorder& recorder = *recorder_ptr;
  Simulation sim(assembly, p.build.options);
  sim.add_observer(&recorder);

  std::unique_ptr<FolderLock> lock;
  const fs::path dir(request.out_dir);
  RunOutcome out;
  out.scenario = p.target.name;
  out.system = p.target.kind == Target::Kind::Model ? p.target.path : p.target.system;
  out.roles = p.build.roles;
  try {
    if (!request.out_dir.empty()) {
      try {
        lock = std::make_unique<FolderLock>(request.out_dir);
      } catch (const FolderBusy& e) {
        throw UsageError(e.what());
      }
      write_file_atomically((dir / "summary.json").string(), running_summary(p));
      recorder.write_csv((dir / "results.csv").string());
    }
    sim.run();
    recorder.close();
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    out.status = "failed";
    out.message = e.what();
    try {  // the rows before the failure, to the file
      recorder.close();
    } catch (const std::exception& not_written) {
      out.message += std::string("; ") + not_written.what();
    }
  }
  out.stats = sim.stats();
  out.stop_reason = sim.stop_reason();
  for (const SimulationWarning& w : sim.warnings()) {  // the components' output checks, each once
    out.warnings.push_back(w.message);
    std::cerr << "warning: " << w.message << "\n";
  }
  out.t_end = p.build.options.t_end;
  out.t_reached = sim.time();
  if (out.status == "ok" && sim.interrupted()) {
    out.status = "interrupted";
    out.message = "interrupted by a signal at t = " + number_text(sim.time()) + " s; the rows up to there are kept";
  } else if (out.status == "ok" && !out.stop_reason.empty() && !p.build.stop_ends_run) {
    out.status = "stopped";
    out.message = "stopped before the end of the run: " + out.stop_reason;
  }
  out.unknowns = assembly.size();
  out.differential = assembly.differential_count();
  out.jacobian_nonzeros = assembly.pattern().nnz();
  out.components = assembly.component_count();
  out.recorded = static_cast<long>(recorder.times().size());
  if (request.recorded) request.recorded(recorder);
  if (!recorder.times().empty()) {
    try {
      for (const auto& rule : p.build.figures) rule(RunData{recorder, sim}, out.figures);
    } catch (const std::exception& e) {
      if (out.message.empty()) out.message = std::string("summary figures unavailable: ") + e.what();
    }
  }
  if (!request.out_dir.empty()) write_file_atomically((dir / "summary.json").string(), summary_json(out));
  return out;
}

int exit_status(const RunOutcome& o) {
  if (o.status == "ok") return 0;
  if (o.status == "interrupted") return 130;
  return 1;
}

// ---------------------------------------------------------------- text
namespace {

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
  double x = 0;
  if (!parse_double(text, x)) throw UsageError(flag + ": '" + text + "' is not a number");
  return x;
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

std::string exact_text(double v) { return number_text(v); }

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
          {"jacobian_reuses", st.jacobian_reuses},
          {"reinits", st.reinits},
          {"ic_newton_iterations", st.ic_newton_iterations},
          {"events", st.events}};
}

std::string summary_json(const RunOutcome& o) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  nlohmann::ordered_json j = {
      {"scenario", o.scenario},
      {"system", o.system},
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
  nlohmann::ordered_json roles = nlohmann::ordered_json::object();
  for (const auto& [name, names] : o.roles) roles[name] = names;
  j["roles"] = roles;
  j["warnings"] = o.warnings;
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace fchps
