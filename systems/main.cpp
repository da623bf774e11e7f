// fchps: the command-line program.
//   fchps list | info <scenario> | run <scenario> [--set k=v]... [--record glob]... [--out DIR]
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "framework/text.hpp"
#include "systems/run.hpp"
#include "systems/scenarios.hpp"
#include "systems/studies.hpp"
#include "systems/sweep.hpp"
#include "systems/sweep_mpi.hpp"
#include "systems/tune.hpp"

#include <mpi.h>

namespace fs = std::filesystem;
using namespace fchps;

namespace {

const char* kUsage = R"(fchps: acausal component models solved as one sparse DAE (IDA + KLU)

usage:
  fchps list                         known scenarios
  fchps info <scenario> [--set k=v]  components, unknowns, Jacobian non-zeros, colours
  fchps run <scenario> [options]     simulate; writes DIR/results.csv and DIR/summary.json
  fchps sweep plan <study> -o M.json [--scenario S] [--set k=v]... [--vary k=v1,v2,...]... [--seeds N]
                                     plan a sweep: robustness (Table 2) or grid (any scenario)
  fchps sweep run M.json [--shard i/n]   run shard i of n (0 <= i < n) of the plan; skips finished rows
  fchps sweep merge M.json           join the rows into M.csv (+ the study's report)
  mpirun -np N fchps sweep mpi M.json    the same under MPI: rank 0 schedules, ranks 1.. run
  fchps robustness [--scenario S] [--set k=v]... [--out DIR]
                                     Table 2 in one command: plan, run (restartable), merge, report
  fchps tune [options]               Q and R of the LQ power split by a genetic algorithm (see fchps tune --help)
  fchps --help

run options:
  --set name=value   a model parameter by path (e.g. r.R=2.2) or a solver setting:
                     t0, t_end, rtol, atol, output_interval, max_step, max_steps,
                     klu_ordering (0 AMD, 1 COLAMD, 2 natural), jacobian (ad|fd),
                     init (consistent|steady|given), reuse_klu_analysis (0|1),
                     linear_solver (klu|dense|band; dense and band for comparison)
  --record pattern   variables to record (names or globs; repeatable; default per scenario)
  --out DIR          output directory (default: results/<scenario>)

exit status: 0 success, 1 the simulation failed (results up to the failure are kept) or a
             sweep has failed or missing rows, 2 bad command line or model error
)";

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
      c.sets.push_back(parse_set(value("--set")));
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

int cmd_info(const Command& c) {
  const PreparedRun p = prepare_run({c.scenario, c.sets, {}, ""});
  const Scenario& sc = *p.scenario;
  Assembly a(*p.model);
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
            << "parameters          " << p.model->parameter_paths().size() << "\n";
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
  const std::string out = c.out.empty() ? (fs::path("results") / c.scenario).string() : c.out;
  const RunOutcome r = run_scenario({c.scenario, c.sets, c.record, out});
  if (!r.stop_reason.empty()) std::cout << "stopped: " << r.stop_reason << "\n";
  for (const auto& [key, value] : r.figures) std::cout << key << " = " << value << "\n";
  const fs::path dir(out);
  std::cout << r.scenario << ": " << r.status << ", t = " << r.t_reached << " s, " << r.stats.steps << " steps, "
            << r.stats.residual_evals << " residuals, " << r.stats.jacobian_evals << " Jacobians, "
            << r.stats.wall_time_s * 1e3 << " ms; wrote " << (dir / "results.csv").string() << " and "
            << (dir / "summary.json").string() << "\n";
  if (r.status != "ok") {
    std::cerr << "fchps: simulation failed: " << r.message << "\n";
    return 1;
  }
  if (!r.message.empty()) std::cerr << "fchps: " << r.message << "\n";
  return 0;
}

// Options of the study commands (sweep, robustness).
struct StudyCommand {
  std::vector<std::string> positional, given;  // given: the options used, to refuse foreign ones
  std::string out, scenario, shard = "0/1";
  KeyValues sets;
  std::vector<Vary> vary;
  int seeds = 1;

  // An option the command does not take is an error, not silently ignored.
  void allow(const std::string& command, const std::vector<std::string>& options) const {
    for (const auto& flag : given)
      if (std::find(options.begin(), options.end(), flag) == options.end())
        throw UsageError(command + " does not take " + flag +
                         (options.empty() ? std::string(" (it takes no options)") : " (it takes " + join_names(options) + ")"));
  }
};

StudyCommand parse_study(const std::vector<std::string>& args) {
  StudyCommand c;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& a = args[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++k];
    };
    if (!a.empty() && a[0] == '-') c.given.push_back(a == "-o" ? "--out" : a);
    if (a == "--set") {
      c.sets.push_back(parse_set(value()));
    } else if (a == "-o" || a == "--out") {
      c.out = value();
    } else if (a == "--scenario") {
      c.scenario = value();
    } else if (a == "--shard") {
      c.shard = value();
    } else if (a == "--vary") {
      c.vary.push_back(parse_vary(value()));
    } else if (a == "--seeds") {
      c.seeds = static_cast<int>(parse_integer("--seeds", value()));
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option '" + a + "'");
    } else {
      c.positional.push_back(a);
    }
  }
  return c;
}

void log_line(const std::string& line) { std::cout << line << std::endl; }

int cmd_sweep(int argc, char** argv) {
  std::vector<std::string> args(argv + 2, argv + argc);
  if (args.empty()) throw UsageError("sweep needs plan, run, merge or mpi");
  const std::string what = args[0];
  const StudyCommand c = parse_study(std::vector<std::string>(args.begin() + 1, args.end()));
  if (what == "plan") c.allow("sweep plan", {"--out", "--scenario", "--set", "--vary", "--seeds"});
  else if (what == "run") c.allow("sweep run", {"--shard"});
  else if (what == "merge" || what == "mpi") c.allow("sweep " + what, {});
  else throw UsageError("unknown sweep command '" + what + "' (known: plan, run, merge, mpi)");
  if (c.positional.size() != 1)
    throw UsageError("sweep " + what + " needs exactly one " + (what == "plan" ? "study name" : "manifest path"));
  if (what == "plan") {
    if (c.out.empty()) throw UsageError("sweep plan needs -o manifest.json");
    const Manifest m = plan_study(c.positional[0], c.scenario, c.sets, c.vary, c.seeds);
    check_items(m);  // every key and value now, not hours later on a cluster
    write_manifest(m, c.out);
    std::cout << "wrote " << c.out << ": study " << m.study << ", " << m.items.size() << " scenarios\n";
    return 0;
  }
  const std::string path = c.positional[0];
  if (what == "mpi") {
    MPI_Init(&argc, &argv);
    int status = 0;
    try {
      status = sweep_mpi(path, std::cout);
    } catch (const UsageError&) {  // a bad manifest: rank 0 has let the workers go already
      MPI_Finalize();
      throw;
    } catch (const std::exception& e) {
      // Other ranks may be waiting for this one: stop them all rather than hang.
      std::cerr << "fchps: sweep mpi: " << e.what() << std::endl;
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
    MPI_Finalize();
    return status;
  }
  const auto [shard, shards] = parse_shard(c.shard);  // before reading: a bad flag is named first
  const Manifest m = read_manifest(path);
  if (what == "run") {
    const ShardReport r = run_shard(path, m, shard, shards, log_line);
    std::cout << "shard " << shard << "/" << shards << ": ran " << r.ran << ", skipped " << r.skipped
              << " already done, " << r.failed << " not ok\n";
    return r.failed > 0 ? 1 : 0;
  }
  return merge_and_report(path, m, std::cout, std::cerr);
}

int cmd_robustness(int argc, char** argv) {
  const StudyCommand c = parse_study(std::vector<std::string>(argv + 2, argv + argc));
  c.allow("robustness", {"--out", "--scenario", "--set"});
  if (!c.positional.empty()) throw UsageError("robustness takes no positional argument ('" + c.positional[0] + "')");
  const fs::path dir = c.out.empty() ? fs::path("results/robustness") : fs::path(c.out);
  const std::string path = (dir / "robustness.json").string();
  const Manifest planned = plan_robustness(c.scenario.empty() ? "sim1" : c.scenario, c.sets);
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
  const ShardReport r = run_shard(path, planned, 0, 1, log_line);
  std::cout << "robustness: ran " << r.ran << ", reused " << r.skipped << ", " << r.failed << " not ok\n";
  return merge_and_report(path, planned, std::cout, std::cerr);
}

// `fchps tune ...`; with --mpi (under mpirun) rank 0 runs the algorithm and
// the other ranks run each generation's scenarios.
int cmd_tune(int argc, char** argv) {
  std::vector<std::string> args(argv + 2, argv + argc);
  const auto mpi = std::find(args.begin(), args.end(), "--mpi");
  if (mpi == args.end()) return tune_command(args, std::cout, std::cerr);
  args.erase(mpi);
  MPI_Init(&argc, &argv);
  WorkerPool pool;
  int status = 0;
  if (pool.is_master()) {
    status = tune_command(args, std::cout, std::cerr,
                          [&pool](const std::vector<SweepItem>& items, const RowCallback& on_row) { pool.run(items, on_row); });
    pool.stop();
  } else {
    pool.serve();
  }
  MPI_Finalize();
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
                      std::strcmp(argv[1], "help") == 0)) {
      std::cout << kUsage;
      return 0;
    }
    if (argc >= 2 && std::strcmp(argv[1], "sweep") == 0) return cmd_sweep(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "robustness") == 0) return cmd_robustness(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "tune") == 0) return cmd_tune(argc, argv);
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
