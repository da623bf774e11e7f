#include "fchps/app/cli.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "fchps/app/files.hpp"
#include "fchps/app/run.hpp"
#include "fchps/app/studies.hpp"
#include "fchps/app/sweep.hpp"
#include "fchps/app/tune.hpp"
#include "fchps/components/library.hpp"
#include "fchps/framework/interrupt.hpp"
#include "fchps/framework/text.hpp"
#include "fchps/systems/addons.hpp"
#include "fchps/systems/library.hpp"

namespace fs = std::filesystem;

namespace fchps {

namespace {

const char* kDescription =
    "fchps: acausal component models solved as one sparse DAE (SUNDIALS IDA + KLU).\n"
    "A TARGET is a scenario file (systems/scenarios), a model file (systems/models, or any path ending in .toml)\n"
    "or a built-in system; `fchps list` shows them all.";

const char* kExitCodes =
    "exit status: 0 success, 1 the simulation failed (results up to the failure are kept) or a sweep has failed or "
    "missing rows, 2 bad command line or model error";

std::string kind_text(SettingKind k) {
  switch (k) {
    case SettingKind::Real: return "number";
    case SettingKind::Integer: return "integer";
    case SettingKind::Flag: return "true|false";
    case SettingKind::Choice: return "choice";
    case SettingKind::Reals: return "numbers v1,v2,...";
    case SettingKind::Text: return "text";
    case SettingKind::Texts: return "texts a,b,...";
  }
  return "";
}

// "  key = value  [unit] (kind, range) help"
void print_setting(std::ostream& out, const SettingSpec& s, const std::string& value, const std::string& origin) {
  out << "  " << s.key << " = " << value;
  if (!s.unit.empty() && s.unit != "1") out << "  [" << s.unit << "]";
  out << "  (" << kind_text(s.kind);
  if (s.kind == SettingKind::Real || s.kind == SettingKind::Integer || s.kind == SettingKind::Reals)
    if (s.range.hi > s.range.lo) out << " in " << s.range.text();
  if (s.kind == SettingKind::Choice) out << ": " << join_names(s.choices, 20);
  out << ")";
  if (!origin.empty() && origin != "default") out << " from " << origin;
  if (!s.help.empty()) out << "  " << s.help;
  out << "\n";
}

int cmd_list(std::ostream& out, bool settings) {
  for (const Target& t : list_targets()) {
    out << t.name << "\t" << t.kind_name() << "\t" << t.description;
    if (t.kind == Target::Kind::Scenario) out << " [" << t.path << ", system " << t.system << "]";
    if (t.kind == Target::Kind::Model) out << " [" << t.path << "]";
    out << "\n";
    if (settings && t.kind == Target::Kind::System)
      for (const auto& s : system_library().at(t.name).settings) print_setting(out, s, "", "");
  }
  if (!settings) out << "(fchps list --settings: every system's settings; fchps info TARGET --parameters: all, with values)\n";
  return 0;
}

int cmd_types(std::ostream& out, const std::string& type) {
  const ComponentRegistry& lib = component_library();
  if (type.empty()) {
    for (const auto& t : lib.types()) out << t.name << "\t" << t.help << "\n";
    return 0;
  }
  const ComponentType& t = lib.at(type);
  out << t.name << ": " << t.help << "\n";
  if (!t.arguments.empty()) {
    out << "structural arguments (read before it is built):\n";
    for (const auto& a : t.arguments) print_setting(out, a, "", "");
  }
  GivenValues none;
  const auto instance = t.make("x", none, "x.");
  out << "ports:";
  for (const Port* p : instance->ports()) out << " " << p->name() << " (" << p->type().domain << ")";
  if (const auto* c = dynamic_cast<const Composite*>(instance.get()))
    for (const auto& [name, port] : c->exposed()) out << " " << name << " (" << port->type().domain << ")";
  out << "\nparameters (set by key, the unit in the name):\n";
  for (const auto& key : instance->parameter_keys()) {
    const Parameter* p = instance->parameter_by_key(key);
    const bool required = std::find(t.required.begin(), t.required.end(), p->name()) != t.required.end();
    out << "  " << key << " = " << (required ? std::string("(required)") : number_text(p->value())) << "  [" << p->unit()
        << "]  " << p->description() << "\n";
  }
  return 0;
}

int cmd_info(std::ostream& out, const std::string& target, const KeyValues& sets, bool parameters) {
  PreparedRun p = prepare_run({target, sets, {}, ""});
  Assembly a = assemble(p);  // what run checks before it runs: the structure and the recorded names
  make_recorder(p, a, "");
  out << "target              " << p.target.name << " (" << p.target.kind_name() << ")  " << p.target.description
      << "\n"
      << "components          " << a.component_count() << "\n"
      << "unknowns            " << a.size() << "\n"
      << "  differential      " << a.differential_count() << "\n"
      << "  algebraic         " << a.size() - a.differential_count() << "\n"
      << "jacobian non-zeros  " << a.pattern().nnz() << "  (incidence " << a.incidence().nnz() << ")\n"
      << "colours (max/comp.) " << a.max_colors() << "\n"
      << "AD sweeps/Jacobian  " << a.total_sweeps() << "  (" << kLanes << " lanes each)\n"
      << "root functions      " << a.root_count() << "\n"
      << "discrete states     " << a.discrete().size() << "\n"
      << "parameters          " << p.build.model->parameter_paths().size() << "\n";
  // Differential states by top-level part (the FCHPS: fc 9 + battery 300 + converter 1 = 310 plant states).
  std::vector<std::pair<std::string, int>> parts;
  for (const auto& u : a.unknowns()) {
    if (!u.differential) continue;
    const std::string part = u.name.substr(0, u.name.find('.'));
    auto it = std::find_if(parts.begin(), parts.end(), [&](const auto& q) { return q.first == part; });
    if (it == parts.end()) parts.emplace_back(part, 1);
    else ++it->second;
  }
  out << "differential by part";
  for (const auto& [part, count] : parts) out << " " << part << " " << count << ";";
  out << "\n";
  if (parameters) {
    out << "settable names (--set key=value, or key = value in the file):\n";
    for (const auto& row : p.settings) print_setting(out, row.spec, row.value, row.origin);
    for (const auto& s : addon_specs()) print_setting(out, s, p.given.has(s.key) ? "(given)" : "false", "");
  }
  return 0;
}

int cmd_run(std::ostream& out, std::ostream& err, const RunRequest& request) {
  const RunOutcome r = run_scenario(request);
  if (!r.stop_reason.empty()) out << "stopped: " << r.stop_reason << "\n";
  for (const auto& [key, value] : r.figures) out << key << " = " << value << "\n";
  const fs::path dir(request.out_dir);
  out << r.scenario << ": " << r.status << ", t = " << r.t_reached << " s, " << r.stats.steps << " steps, "
      << r.stats.residual_evals << " residuals, " << r.stats.jacobian_evals << " Jacobians, "
      << r.stats.wall_time_s * 1e3 << " ms; wrote " << (dir / "results.csv").string() << " and "
      << (dir / "summary.json").string() << "\n";
  if (r.status == "failed") err << "fchps: simulation failed: " << r.message << "\n";
  else if (!r.message.empty()) err << "fchps: " << r.message << "\n";
  return exit_status(r);
}

KeyValues parsed_sets(const std::vector<std::string>& texts) {
  KeyValues out;
  for (const auto& t : texts) out.push_back(parse_set(t));
  return out;
}

void log_line(const std::string& line) { std::cout << line << std::endl; }

std::pair<double, double> parse_range(const std::string& flag, const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw UsageError(flag + " expects MIN:MAX, got '" + text + "'");
  return {parse_number(flag, text.substr(0, colon)), parse_number(flag, text.substr(colon + 1))};
}

// The pagmo2 and MPI verbs live in libfchps_parallel (app/parallel_verbs.hpp),
// loaded when one of them runs, from the folder of this library, unless the
// process has it already (a static build, a program linking it).
template <class Entry>
Entry parallel_entry(const char* name) {
  if (void* linked = dlsym(RTLD_DEFAULT, name)) return reinterpret_cast<Entry>(linked);
  static void* library = [] {
    Dl_info self{};
    dladdr(reinterpret_cast<void*>(&parallel_entry<Entry>), &self);
    const fs::path dir = self.dli_fname ? fs::path(self.dli_fname).parent_path() : fs::path();
    const std::string path = (dir / FCHPS_PARALLEL_LIBRARY).string();
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw UsageError(std::string("this verb needs the library ") + path + ": " + dlerror());
    return handle;
  }();
  void* entry = dlsym(library, name);
  if (!entry) throw UsageError(std::string("the library ") + FCHPS_PARALLEL_LIBRARY + " has no " + name);
  return reinterpret_cast<Entry>(entry);
}

int cmd_tune(std::ostream& out, TuneOptions o, bool mpi, int argc, char** argv) {
  o.progress_bar = &out == &std::cout && isatty(STDOUT_FILENO);
  using Entry = int (*)(std::ostream&, const TuneOptions&, bool, int, char**);
  return parallel_entry<Entry>("fchps_parallel_tune")(out, o, mpi, argc, argv);
}

int cmd_sweep_mpi(std::ostream& out, std::ostream& err, const std::string& path, int argc, char** argv) {
  using Entry = int (*)(std::ostream&, std::ostream&, const std::string&, int, char**);
  return parallel_entry<Entry>("fchps_parallel_sweep_mpi")(out, err, path, argc, argv);
}

}  // namespace

int fchps_main(int argc, char** argv, std::ostream& out, std::ostream& err) {
  CLI::App app{kDescription, "fchps"};
  app.footer(kExitCodes);
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("fchps ") + code_version());

  // Shared option sets.
  std::string target, out_dir, scenario, manifest, study, shard = "0/1", type;
  std::vector<std::string> sets, record, vary;
  bool parameters = false, settings = false;
  int seeds = 1;
  auto add_sets = [&sets](CLI::App* c) {
    c->add_option("--set", sets, "key=value: a setting, a parameter by key (r.R_Ohm) or a run setting (run.t_end_s)")
        ->type_name("KEY=VALUE");
  };

  auto* list = app.add_subcommand("list", "the scenarios, model files and systems (run targets)");
  list->add_flag("--settings", settings, "also every system's declared settings");
  auto* types = app.add_subcommand("types", "the component library's types (what a model file can use)");
  types->add_option("type", type, "a type: its arguments, ports and parameters");
  auto* info = app.add_subcommand("info", "the target's DAE: components, unknowns, Jacobian non-zeros, colours");
  info->add_option("target", target, "scenario, model file or system")->required();
  add_sets(info);
  info->add_flag("--parameters", parameters, "every settable name with its unit and value");
  auto* run = app.add_subcommand("run", "simulate; writes DIR/results.csv and DIR/summary.json");
  run->add_option("target", target, "scenario, model file or system")->required();
  add_sets(run);
  run->add_option("--record", record, "variables and observables to record (names or globs; default per system)");
  run->add_option("--out", out_dir, "output directory (default results/<target>)");

  auto* sweep = app.add_subcommand("sweep", "file-based sweeps: plan, run shards, merge; or under MPI");
  sweep->require_subcommand(1);
  auto* plan = sweep->add_subcommand("plan", "plan a sweep: robustness (Table 2) or grid (any target)");
  plan->add_option("study", study, "robustness | grid")->required();
  plan->add_option("-o,--out", out_dir, "the manifest to write (M.json)")->required();
  plan->add_option("--scenario", scenario, "the target (robustness: default sim1)");
  add_sets(plan);
  plan->add_option("--vary", vary, "grid: key=v1,v2,... (the Cartesian product of all --vary)");
  plan->add_option("--seeds", seeds, "grid: repeat each point with noise.seed = 1..N")->check(CLI::Range(1, 1000000));
  auto* sweep_run = sweep->add_subcommand("run", "run shard i of n of a plan; skips finished rows");
  sweep_run->add_option("manifest", manifest, "M.json")->required();
  sweep_run->add_option("--shard", shard, "i/n with 0 <= i < n (default 0/1: all)");
  auto* merge = sweep->add_subcommand("merge", "join the rows into M.csv (+ the study's report)");
  merge->add_option("manifest", manifest, "M.json")->required();
  auto* mpi = sweep->add_subcommand("mpi", "the same under mpirun: rank 0 schedules, ranks 1.. run");
  mpi->add_option("manifest", manifest, "M.json")->required();

  auto* robustness = app.add_subcommand("robustness", "Table 2 in one command: plan, run (restartable), merge, report");
  robustness->add_option("--scenario", scenario, "the FCHPS scenario (default sim1)");
  add_sets(robustness);
  robustness->add_option("--out", out_dir, "output directory (default results/robustness)");

  TuneOptions tune_options;
  bool tune_mpi = false, no_plot = false;
  std::string q_I_range, q_soc_range;
  auto* tune_cmd = app.add_subcommand(
      "tune",
      "Q of the LQ power split by a genetic algorithm: minimises int (lambda_O2 - 2)^2 dt over a 30 -> 35 kW step "
      "with R = 1e6 fixed (the gain depends on Q/R only), beside the paper's Q = diag(10, 0.143)");
  tune_cmd->add_option("--algorithm", tune_options.algorithm, "sga (pagmo2's genetic algorithm, default) or cmaes");
  tune_cmd->add_option("--generations", tune_options.generations, "generations after the initial population (10)")
      ->check(CLI::Range(1, 100000));
  tune_cmd->add_option("--population", tune_options.population,
                       "individuals per generation (20, the paper's; sga: even, >= 2; cmaes: >= 5)")
      ->check(CLI::Range(0, 100000));
  tune_cmd->add_option("--seed", tune_options.seed, "seeds the initial population and the algorithm (1)");
  tune_cmd->add_option("--scenario", tune_options.scenario, "the manoeuvre (step-30-35)");
  add_sets(tune_cmd);
  tune_cmd->add_option("--log10-q-I", q_I_range, "search range of log10 q_I_conv [1/A^2], MIN:MAX (-2:4)");
  tune_cmd->add_option("--log10-q-soc", q_soc_range, "search range of log10 q_soc, MIN:MAX (-4:2)");
  tune_cmd->add_option("--penalty", tune_options.penalty, "cost of a failed run (1000)");
  tune_cmd->add_flag("--no-plot", no_plot, "skip DIR/history.png");
  tune_cmd->add_flag("--mpi", tune_mpi, "under mpirun: each generation's runs go to the other ranks");
  tune_cmd->add_option("--out", tune_options.out_dir, "output directory (results/tune)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    out << app.help(e.get_name().empty() ? "" : e.get_name());
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::CallForVersion&) {
    out << "fchps " << code_version() << "\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    err << "fchps: " << e.what() << "\n(fchps --help, fchps <verb> --help)\n";
    return 2;
  }
  // Help of a nested verb: CLI11 reports it through the exception of the innermost app.
  // SIGINT and SIGTERM end a run at its next step, with its rows and a summary that says so.
  std::signal(SIGINT, [](int) { request_stop(); });
  std::signal(SIGTERM, [](int) { request_stop(); });
  try {
    if (list->parsed()) return cmd_list(out, settings);
    if (types->parsed()) return cmd_types(out, type);
    if (info->parsed()) return cmd_info(out, target, parsed_sets(sets), parameters);
    if (run->parsed()) {
      const std::string dir = out_dir.empty() ? (fs::path("results") / fs::path(target).stem()).string() : out_dir;
      return cmd_run(out, err, {target, parsed_sets(sets), record, dir});
    }
    if (plan->parsed()) {
      std::vector<Vary> varied;
      for (const auto& v : vary) varied.push_back(parse_vary(v));
      const Manifest m = plan_study(study, scenario, parsed_sets(sets), varied, seeds);
      check_items(m);  // every key and value now, not hours later on a cluster
      write_manifest(m, out_dir);
      out << "wrote " << out_dir << ": study " << m.study << ", " << m.items.size() << " scenarios\n";
      return 0;
    }
    if (mpi->parsed()) return cmd_sweep_mpi(out, err, manifest, argc, argv);
    if (sweep_run->parsed()) {
      const auto [i, n] = parse_shard(shard);  // before reading: a bad flag is named first
      const Manifest m = read_manifest(manifest);
      const ShardReport r = run_shard(manifest, m, i, n, log_line);
      out << "shard " << i << "/" << n << ": ran " << r.ran << ", skipped " << r.skipped << " already done, " << r.failed
          << " not ok\n";
      return r.failed > 0 ? 1 : 0;
    }
    if (merge->parsed()) return merge_and_report(manifest, read_manifest(manifest), out, err);
    if (robustness->parsed())
      return robustness_study(scenario.empty() ? "sim1" : scenario, parsed_sets(sets), out_dir, out, err, log_line);
    if (tune_cmd->parsed()) {
      tune_options.sets = parsed_sets(sets);
      tune_options.plot = !no_plot;
      if (!q_I_range.empty()) std::tie(tune_options.log10_q_I_min, tune_options.log10_q_I_max) = parse_range("--log10-q-I", q_I_range);
      if (!q_soc_range.empty())
        std::tie(tune_options.log10_q_soc_min, tune_options.log10_q_soc_max) = parse_range("--log10-q-soc", q_soc_range);
      return cmd_tune(out, tune_options, tune_mpi, argc, argv);
    }
  } catch (const UsageError& e) {
    err << "fchps: " << e.what() << "\n";
    return 2;
  } catch (const OutputError& e) {
    err << "fchps: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    err << "fchps: " << e.what() << "\n";
    return 2;
  }
  err << "fchps: no command given (fchps --help)\n";
  return 2;
}

}  // namespace fchps
