// fchps._fchps: the Python module over the app layer. Runs go through
// run_scenario (app/run.hpp), so a run from Python is exactly `fchps run`
// with the same target lookup, keys, units and checks; the component
// library and the studies are the ones the command line uses. The solver
// runs with the GIL released, so Python threads can run models in parallel.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fchps/app/files.hpp"
#include "fchps/app/input_file.hpp"
#include "fchps/app/run.hpp"
#include "fchps/app/studies.hpp"
#include "fchps/app/sweep.hpp"
#include "fchps/app/tune.hpp"
#include "fchps/components/library.hpp"
#include "fchps/framework/settings.hpp"
#include "fchps/framework/text.hpp"

namespace py = pybind11;

namespace fchps {
namespace {

// ---------------------------------------------------------------- exceptions
struct Errors {
  PyObject* base = nullptr;    // fchps.FchpsError(Exception)
  PyObject* usage = nullptr;   // fchps.UsageError(FchpsError, ValueError)
  PyObject* model = nullptr;   // fchps.ModelError(FchpsError)
  PyObject* run = nullptr;     // fchps.RunError(FchpsError)
  PyObject* output = nullptr;  // fchps.OutputError(FchpsError, OSError)
};
Errors errors;

PyObject* new_error(py::module_& m, const char* name, const char* doc, std::vector<PyObject*> bases) {
  py::tuple b(bases.size());
  for (std::size_t k = 0; k < bases.size(); ++k) b[k] = py::reinterpret_borrow<py::object>(bases[k]);
  PyObject* type = PyErr_NewExceptionWithDoc((std::string("fchps.") + name).c_str(), doc, b.ptr(), nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(type));
  return type;
}

// ---------------------------------------------------------------- values
// A Python value as the text `--set` would take: numbers exactly (the
// shortest text that reads back as the same double), booleans true/false,
// sequences v1,v2,...
std::string set_text(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v) || py::hasattr(v, "__float__")) {
    if (py::hasattr(v, "dtype") && py::str(v.attr("dtype").attr("kind")).cast<std::string>() == "b")
      return v.cast<bool>() ? "true" : "false";
    return exact_text(py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>());
  }
  if (py::isinstance<py::sequence>(v) || py::hasattr(v, "__iter__")) {
    std::string out;
    for (const auto& item : py::iter(v)) out += (out.empty() ? "" : ",") + set_text(key, item);
    return out;
  }
  throw UsageError("'" + key + "': cannot take a value of type " + py::str(py::type::of(v).attr("__name__")).cast<std::string>());
}

// Settings from a dict (in its order) or None.
KeyValues sets_from(const py::object& sets) {
  KeyValues out;
  if (sets.is_none()) return out;
  if (!py::isinstance<py::dict>(sets)) throw UsageError("settings are a dict {key: value}");
  for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(sets)) {
    const std::string key = py::str(k).cast<std::string>();
    out.emplace_back(key, set_text(key, v));
  }
  return out;
}

template <class Json>
py::object json_to_python(const Json& j) {
  return py::module_::import("json").attr("loads")(j.dump(-1, ' ', false, Json::error_handler_t::replace));
}
py::object json_text_to_python(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

py::dict target_dict(const Target& t) {
  py::dict d;
  d["name"] = t.name;
  d["kind"] = t.kind_name();
  d["path"] = t.path;
  d["system"] = t.system;
  d["description"] = t.description;
  return d;
}

// ---------------------------------------------------------------- results
struct Recording {
  std::vector<std::string> names, units;
  std::vector<double> time;
  std::vector<std::vector<double>> columns;
  std::vector<std::pair<double, std::string>> events;
};

void take(const Recorder& r, Recording& out) {
  out.names = r.names();
  out.units = r.units();
  out.time = r.times();
  out.columns.assign(out.names.size(), std::vector<double>(out.time.size()));
  for (std::size_t i = 0; i < r.rows().size(); ++i)
    for (std::size_t c = 0; c < out.names.size(); ++c) out.columns[c][i] = r.rows()[i][c];
  for (const auto& e : r.events()) out.events.emplace_back(e.t, e.description);
}

struct Result {
  RunOutcome outcome;
  Recording recording;
  std::string out_dir;
  double started = 0, ended = 0;  // the run without the GIL, on the monotonic clock [s]

  std::size_t index(const std::string& name) const {
    for (std::size_t c = 0; c < recording.names.size(); ++c)
      if (recording.names[c] == name) return c;
    std::string message = "'" + name + "' is not recorded";
    const auto near = close_matches(name, recording.names);
    message += near.empty() ? " (Result.columns lists what is)" : "; did you mean " + join_names(near) + "?";
    throw py::key_error(message);
  }
  py::array_t<double> column(const std::string& name) const {
    if (name == "time" || name == "t") return py::array_t<double>(recording.time.size(), recording.time.data());
    const auto& c = recording.columns[index(name)];
    return py::array_t<double>(c.size(), c.data());
  }
  std::string unit(const std::string& name) const {
    if (name == "time" || name == "t") return "s";
    return recording.units[index(name)];
  }
};

// Runs a request with the GIL released; the recorder's rows are copied out
// before it goes (also those of a failed run).
std::shared_ptr<Result> run_request(RunRequest request) {
  auto result = std::make_shared<Result>();
  result->out_dir = request.out_dir;
  request.recorded = [&result](const Recorder& r) { take(r, result->recording); };
  {
    py::gil_scoped_release release;
    const auto now = [] { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); };
    result->started = now();
    result->outcome = run_scenario(request);
    result->ended = now();
  }
  return result;
}

// A run that did not end well raises RunError with the message; the partial
// result is the exception's `result`.
std::shared_ptr<Result> checked(std::shared_ptr<Result> result, bool check) {
  if (check && result->outcome.status != "ok") {
    const RunOutcome& o = result->outcome;
    const std::string message = o.scenario + ": " + o.status + ": " + o.message;
    py::object error = py::reinterpret_borrow<py::object>(errors.run)(message);
    error.attr("result") = py::cast(result);
    error.attr("status") = o.status;
    error.attr("message") = o.message;
    PyErr_SetObject(errors.run, error.ptr());
    throw py::error_already_set();
  }
  return result;
}

RunRequest make_request(const std::string& target, const py::object& sets,
                        const std::optional<std::vector<std::string>>& record, const std::optional<std::string>& out) {
  return {target, sets_from(sets), record.value_or(std::vector<std::string>{}), out.value_or("")};
}

// ---------------------------------------------------------------- scenarios
// A target with settings, checked as they are given.
class Scenario {
 public:
  Scenario(const std::string& target, const py::object& sets, const std::optional<std::vector<std::string>>& record)
      : target_(find_target(target)), request_{target, sets_from(sets), record.value_or(std::vector<std::string>{}), ""} {
    prepare();
  }
  const Target& target() const { return target_; }

  // Sets a key and checks the whole request at once: a bad key or value raises here.
  Scenario& set(const std::string& key, const py::object& value) { return add_sets({{key, set_text(key, value)}}); }
  Scenario& update(const py::object& sets) { return add_sets(sets_from(sets)); }
  py::dict sets() const {
    py::dict d;
    for (const auto& [k, v] : request_.sets) d[py::str(k)] = v;
    return d;
  }
  std::vector<std::string> record() const { return request_.record; }
  void set_record(const std::vector<std::string>& record) {
    const auto before = request_.record;
    request_.record = record;
    try {
      check();
    } catch (...) {
      request_.record = before;
      throw;
    }
  }
  // Every settable key with its value now, unit, origin and help.
  py::list settings() const {
    py::list out;
    for (const auto& row : settings_) {
      py::dict d;
      d["key"] = row.spec.key;
      d["value"] = row.value;
      d["unit"] = row.spec.unit;
      d["origin"] = row.origin;
      d["help"] = row.spec.help;
      out.append(d);
    }
    return out;
  }
  std::string value(const std::string& key) const {
    std::vector<std::string> keys;
    for (const auto& row : settings_) {
      if (row.spec.key == key) return row.value;
      keys.push_back(row.spec.key);
    }
    std::string message = "unknown key '" + key + "' for " + target_.name;
    const auto near = close_matches(key, keys);
    if (!near.empty()) message += "; did you mean " + join_names(near) + "?";
    throw py::key_error(message);
  }
  void check() const {
    py::gil_scoped_release release;
    check_run(request_);
  }
  std::shared_ptr<Result> run(const std::optional<std::string>& out, bool check_status) const {
    RunRequest r = request_;
    r.out_dir = out.value_or("");
    return checked(run_request(std::move(r)), check_status);
  }

 private:
  // Appends settings and checks the whole request; if it is refused, the
  // scenario keeps the settings it had.
  Scenario& add_sets(KeyValues more) {
    KeyValues before = request_.sets;
    for (auto& kv : more) request_.sets.push_back(std::move(kv));
    try {
      prepare();
    } catch (...) {
      request_.sets = std::move(before);
      throw;
    }
    return *this;
  }
  void prepare() {
    py::gil_scoped_release release;
    settings_ = prepare_run(request_).settings;
  }
  Target target_;
  RunRequest request_;
  std::vector<SettingRow> settings_;
};

// ---------------------------------------------------------------- library
py::dict type_info(const std::string& name) {
  const ComponentType& t = component_library().at(name);
  py::dict d;
  d["name"] = t.name;
  d["help"] = t.help;
  py::list arguments;
  for (const auto& a : t.arguments) {
    py::dict ad;
    ad["key"] = a.key;
    ad["unit"] = a.unit;
    ad["help"] = a.help;
    arguments.append(ad);
  }
  d["arguments"] = arguments;
  GivenValues none;
  const auto instance = t.make("x", none, "x.");
  py::dict ports;
  for (const Port* p : instance->ports()) ports[py::str(p->name())] = p->type().domain;
  if (const auto* c = dynamic_cast<const Composite*>(instance.get()))
    for (const auto& [port_name, port] : c->exposed()) ports[py::str(port_name)] = port->type().domain;
  d["ports"] = ports;
  py::list parameters;
  for (const auto& key : instance->parameter_keys()) {
    const Parameter* p = instance->parameter_by_key(key);
    py::dict pd;
    pd["key"] = key;
    pd["unit"] = p->unit();
    pd["description"] = p->description();
    const bool required = std::find(t.required.begin(), t.required.end(), p->name()) != t.required.end();
    pd["required"] = required;
    pd["default"] = required ? py::object(py::none()) : py::object(py::float_(p->value()));
    parameters.append(pd);
  }
  d["parameters"] = parameters;
  return d;
}

// ---------------------------------------------------------------- studies
// Study logs go to the process's standard output like the command line's,
// or nowhere.
struct Log {
  explicit Log(bool quiet) : out(quiet ? static_cast<std::ostream&>(sink) : std::cout) {}
  std::ostringstream sink;
  std::ostream& out;
  std::function<void(const std::string&)> lines() {
    return [this](const std::string& line) { out << line << std::endl; };
  }
};

py::list rows_list(const std::vector<nlohmann::json>& rows) {
  py::list out;
  for (const auto& row : rows) out.append(json_to_python(row));
  return out;
}

py::dict robustness(const std::string& scenario, const py::object& sets, const std::string& out, bool quiet) {
  Log log(quiet);
  const KeyValues kv = sets_from(sets);
  int status = 0;
  std::vector<RobustnessRow> table, combinations;
  const std::string dir = out.empty() ? "results/robustness" : out;
  {
    py::gil_scoped_release release;
    status = robustness_study(scenario, kv, dir, log.out, log.out, log.lines());
    const std::string manifest = dir + "/robustness.json";
    const Manifest m = read_manifest(manifest);
    table = robustness_table(m, merge_sweep(manifest, m), &combinations);
  }
  auto rows = [](const std::vector<RobustnessRow>& t) {
    py::list l;
    for (const auto& r : t) {
      py::dict d;
      d["parameter"] = r.parameter;
      d["variation"] = r.variation;
      d["paper_e_pct2"] = r.paper_e_pct2;
      d["e_pct2"] = r.e_pct2;
      d["first_order_pct2"] = r.first_order_pct2;
      d["integral_s"] = r.integral_s;
      d["max_difference"] = r.max_difference;
      d["status"] = r.status;
      l.append(d);
    }
    return l;
  };
  py::dict d;
  d["status"] = status;
  d["out"] = dir;
  d["table"] = rows(table);
  d["combinations"] = rows(combinations);
  return d;
}

py::dict tune_study(const std::string& scenario, const std::string& algorithm, int generations, int population,
                    unsigned seed, const py::object& sets, const std::string& out, std::pair<double, double> q_I,
                    std::pair<double, double> q_soc, double penalty, bool compare_paper, bool plot, bool quiet) {
  Log log(quiet);
  TuneOptions o;
  o.scenario = scenario;
  o.algorithm = algorithm;
  o.generations = generations;
  o.population = population;
  o.seed = seed;
  o.sets = sets_from(sets);
  o.out_dir = out;
  std::tie(o.log10_q_I_min, o.log10_q_I_max) = q_I;
  std::tie(o.log10_q_soc_min, o.log10_q_soc_max) = q_soc;
  o.penalty = penalty;
  o.compare_paper = compare_paper;
  o.plot = plot;
  TuneResult r;
  {
    py::gil_scoped_release release;
    r = tune(o, log.out);
  }
  auto point = [](const TunePoint& p) {
    py::dict d;
    d["log10_q_I"] = p.log10_q_I;
    d["log10_q_soc"] = p.log10_q_soc;
    d["cost"] = p.cost;
    return d;
  };
  py::list history;
  for (const auto& g : r.history) {
    py::dict d;
    d["generation"] = g.generation;
    d["evaluations"] = g.evaluations;
    d["best"] = point(g.best);
    d["mean_cost"] = g.mean_cost;
    history.append(d);
  }
  py::dict d;
  d["best"] = point(r.best);
  d["history"] = history;
  d["paper_cost"] = r.paper_cost;
  d["evaluations"] = r.evaluations;
  d["simulations"] = r.simulations;
  d["penalised"] = r.penalised;
  d["wall_time_s"] = r.wall_time_s;
  d["out"] = out;
  return d;
}

py::dict sweep_plan(const std::string& study, const std::string& out, const std::string& scenario,
                    const py::object& sets, const py::object& vary, int seeds) {
  std::vector<Vary> varied;
  if (!vary.is_none()) {
    if (!py::isinstance<py::dict>(vary)) throw UsageError("vary is a dict {key: [v1, v2, ...]}");
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(vary)) {
      Vary one{py::str(k).cast<std::string>(), {}};
      for (const auto& item : py::iter(v)) one.values.push_back(set_text(one.key, item));
      varied.push_back(std::move(one));
    }
  }
  const KeyValues kv = sets_from(sets);
  Manifest m;
  {
    py::gil_scoped_release release;
    m = plan_study(study, scenario, kv, varied, seeds);
    check_items(m);
    write_manifest(m, out);
  }
  py::dict d;
  d["manifest"] = out;
  d["study"] = m.study;
  py::list ids;
  for (const auto& item : m.items) ids.append(item.id);
  d["items"] = ids;
  return d;
}

py::dict sweep_run(const std::string& manifest, int shard, int shards, bool quiet) {
  Log log(quiet);
  if (shards < 1 || shard < 0 || shard >= shards)
    throw UsageError("shard " + std::to_string(shard) + " of " + std::to_string(shards) + ": need 0 <= shard < shards");
  ShardReport r;
  {
    py::gil_scoped_release release;
    r = run_shard(manifest, read_manifest(manifest), shard, shards, log.lines());
  }
  py::dict d;
  d["ran"] = r.ran;
  d["skipped"] = r.skipped;
  d["failed"] = r.failed;
  return d;
}

py::dict sweep_merge(const std::string& manifest, bool quiet) {
  Log log(quiet);
  int status = 0;
  MergeReport merged;
  {
    py::gil_scoped_release release;
    const Manifest m = read_manifest(manifest);
    status = merge_and_report(manifest, m, log.out, log.out);
    merged = merge_sweep(manifest, m);
  }
  py::dict d;
  d["status"] = status;
  d["rows"] = rows_list(merged.rows);
  d["missing"] = merged.missing;
  d["failed"] = merged.failed;
  d["csv"] = merged_csv_path(manifest);
  return d;
}

}  // namespace
}  // namespace fchps

PYBIND11_MODULE(_fchps, m) {
  using namespace fchps;
  m.doc() = "fchps: acausal component models solved as one sparse DAE (SUNDIALS IDA + KLU). "
            "The compiled part of the fchps package; use it through `import fchps`.";

  errors.base = new_error(m, "FchpsError", "Base class of the errors fchps raises.", {PyExc_Exception});
  errors.usage = new_error(m, "UsageError",
                           "Bad input: an unknown target, key, type or port, a value in the wrong unit or out of "
                           "bounds. The message names the key and where it was given, with close matches. "
                           "The command line exits with 2 for these.",
                           {errors.base, PyExc_ValueError});
  errors.model = new_error(m, "ModelError",
                           "A model that cannot be built or solved as written (a structural error found while "
                           "flattening: an unbalanced component, a missing ground).",
                           {errors.base});
  errors.run = new_error(m, "RunError",
                         "A run that did not end well (status failed, stopped or interrupted). `message` is the "
                         "solver's or the component's reason, `status` the run's status, and `result` the Result "
                         "with every row recorded before the failure.",
                         {errors.base});
  errors.output = new_error(m, "OutputError", "A result file that could not be written (the path and the reason).",
                            {errors.base, PyExc_OSError});
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UsageError& e) {
      PyErr_SetString(errors.usage, e.what());
    } catch (const SettingError& e) {
      PyErr_SetString(errors.usage, e.what());
    } catch (const InputFileError& e) {
      PyErr_SetString(errors.usage, e.what());
    } catch (const ModelError& e) {
      PyErr_SetString(errors.model, e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(errors.output, e.what());
    }
  });

  m.attr("__version__") = FCHPS_VERSION;
  m.def("code_version", &code_version, "The code version stamped into results: the project version and git describe.");
  m.def("scenario_dir", &scenario_dir,
        "The folder of the bundled scenario files ($FCHPS_SCENARIO_DIR overrides; installed: <prefix>/share/fchps/scenarios).");
  m.def("model_dir", &model_dir,
        "The folder of the bundled model files ($FCHPS_MODEL_DIR overrides; installed: <prefix>/share/fchps/models).");
  m.def(
      "targets",
      [] {
        py::list out;
        for (const auto& t : list_targets()) out.append(target_dict(t));
        return out;
      },
      "Every run target, as `fchps list` shows them: scenario files, model files and built-in systems, each a dict "
      "with name, kind ('scenario', 'model' or 'system'), path, system and description.");
  m.def(
      "find_target", [](const std::string& name) { return target_dict(find_target(name)); }, py::arg("name"),
      "The target a name stands for (a scenario file first, then a model file, then a system) or a path ending in "
      ".toml, as a dict like targets() gives. Raises UsageError naming close matches.");
  m.def(
      "types",
      [] {
        py::dict out;
        for (const auto& t : component_library().types()) out[py::str(t.name)] = t.help;
        return out;
      },
      "The component library's types (what a model file or fchps.Model can use): {type name: one-line help}.");
  m.def("type_info", &type_info, py::arg("type"),
        "One library type, as `fchps types TYPE` prints it: a dict with name, help, arguments (structural, read before "
        "it is built), ports {name: domain} and parameters (key with the unit in the name, unit, description, "
        "required, default). Raises UsageError for an unknown type, naming close ones.");

  py::class_<Result, std::shared_ptr<Result>>(
      m, "Result",
      "The outcome of one run: its status and message, the recorded columns as NumPy arrays by name "
      "(result['c.v'], result.time), their units, the events and the summary (what summary.json holds) as a dict.")
      .def_property_readonly(
          "status", [](const Result& r) { return r.outcome.status; },
          "ok, stopped (a component's protective stop before t_end), interrupted, or failed.")
      .def_property_readonly(
          "ok", [](const Result& r) { return r.outcome.status == "ok"; }, "True when the status is ok.")
      .def_property_readonly(
          "message", [](const Result& r) { return r.outcome.message; },
          "Why the run did not end well (empty when it did).")
      .def_property_readonly(
          "stop_reason", [](const Result& r) { return r.outcome.stop_reason; },
          "A component's stop request (a cut-off voltage), if any.")
      .def_property_readonly(
          "scenario", [](const Result& r) { return r.outcome.scenario; }, "The target's name.")
      .def_property_readonly(
          "system", [](const Result& r) { return r.outcome.system; }, "The system it built (a model file's path).")
      .def_property_readonly(
          "t_end", [](const Result& r) { return r.outcome.t_end; }, "The planned end time [s].")
      .def_property_readonly(
          "t_reached", [](const Result& r) { return r.outcome.t_reached; }, "The time the run reached [s].")
      .def_property_readonly(
          "out", [](const Result& r) { return r.out_dir; },
          "The folder holding results.csv and summary.json (empty when nothing was written).")
      .def_property_readonly(
          "wall_interval", [](const Result& r) { return std::make_pair(r.started, r.ended); },
          "(start, end) of the run on the clock of time.monotonic() [s], taken where it ran without the GIL.")
      .def_property_readonly(
          "columns", [](const Result& r) { return r.recording.names; },
          "The recorded names, in column order (time is Result.time, not listed).")
      .def_property_readonly(
          "units",
          [](const Result& r) {
            py::dict d;
            for (std::size_t c = 0; c < r.recording.names.size(); ++c) d[py::str(r.recording.names[c])] = r.recording.units[c];
            return d;
          },
          "{column: unit}, as the CSV header writes them.")
      .def_property_readonly(
          "time", [](const Result& r) { return r.column("time"); }, "The output times [s] as a NumPy array.")
      .def("column", &Result::column, py::arg("name"),
           "A recorded column as a NumPy array (a copy); 'time' or 't' gives the output times. KeyError naming close "
           "matches if it was not recorded.")
      .def("__getitem__", &Result::column, py::arg("name"), "result[name]: the same as column(name).")
      .def(
          "__contains__",
          [](const Result& r, const std::string& name) {
            return name == "time" || name == "t" ||
                   std::find(r.recording.names.begin(), r.recording.names.end(), name) != r.recording.names.end();
          },
          py::arg("name"), "True if the name is a recorded column (or time).")
      .def(
          "__len__", [](const Result& r) { return r.recording.time.size(); }, "The number of output rows.")
      .def("unit", &Result::unit, py::arg("name"), "The unit of a recorded column ('s' for time).")
      .def_property_readonly(
          "events",
          [](const Result& r) { return r.recording.events; },
          "The events handled, as (time [s], description) pairs.")
      .def_property_readonly(
          "figures",
          [](const Result& r) {
            py::dict d;
            for (const auto& [k, v] : r.outcome.figures) d[py::str(k)] = v;
            return d;
          },
          "The system's summary figures {name: value} (soc_final, lambda_O2 at the plateaus, ...).")
      .def_property_readonly(
          "stats", [](const Result& r) { return json_to_python(solver_stats_json(r.outcome.stats)); },
          "The solver's statistics (steps, residual and Jacobian evaluations, KLU counts, wall time) as a dict.")
      .def_property_readonly(
          "summary", [](const Result& r) { return json_text_to_python(summary_json(r.outcome)); },
          "Everything summary.json holds, as a dict: status, message, sizes, solver statistics, the figures and the "
          "roles.")
      .def("__repr__", [](const Result& r) {
        return "<fchps.Result " + r.outcome.scenario + ": " + r.outcome.status + ", t = " + number_text(r.outcome.t_reached) +
               " s, " + std::to_string(r.recording.time.size()) + " rows x " + std::to_string(r.recording.names.size()) +
               " columns>";
      });

  py::class_<Scenario>(
      m, "Scenario",
      "A run target (a scenario, a model file or a system, found like on the command line) with settings given by "
      "key, the same keys and units as `--set` (a setting, a parameter such as 'r.R_Ohm', a run setting such as "
      "'run.t_end_s'). Every key and value is checked when given: a mistake raises UsageError naming the key.")
      .def(py::init<const std::string&, const py::object&, const std::optional<std::vector<std::string>>&>(),
           py::arg("target"), py::arg("set") = py::none(), py::arg("record") = py::none(),
           "Scenario(target, set=None, record=None): the target by name or .toml path, optional settings {key: value} "
           "and outputs (names or globs; default: the system's).")
      .def_property_readonly(
          "name", [](const Scenario& s) { return s.target().name; }, "The target's name.")
      .def_property_readonly(
          "kind", [](const Scenario& s) { return std::string(s.target().kind_name()); },
          "'scenario', 'model' or 'system'.")
      .def_property_readonly(
          "path", [](const Scenario& s) { return s.target().path; }, "The file (scenario and model files).")
      .def_property_readonly(
          "system", [](const Scenario& s) { return s.target().system; }, "The built-in system (scenarios, systems).")
      .def_property_readonly(
          "description", [](const Scenario& s) { return s.target().description; }, "The target's description.")
      .def("set", &Scenario::set, py::arg("key"), py::arg("value"), py::return_value_policy::reference_internal,
           "Sets one key (a number, bool, string or sequence) and returns the scenario. UsageError naming the key "
           "(and the nearest known keys) if it is unknown, in another unit or out of bounds.")
      .def("update", &Scenario::update, py::arg("set"), py::return_value_policy::reference_internal,
           "Sets several keys from a dict, checked together; returns the scenario.")
      .def_property_readonly("sets", &Scenario::sets, "The keys given so far {key: text}, in order.")
      .def_property("record", &Scenario::record, &Scenario::set_record,
                    "What is recorded (names or globs); empty: the system's default. Checked when set.")
      .def("settings", &Scenario::settings,
           "Every settable key with its value now: a list of dicts with key, value (as --set would write it), unit, "
           "origin (default, a file position or --set) and help; what `fchps info TARGET --parameters` lists.")
      .def("value", &Scenario::value, py::arg("key"),
           "The value of one settable key now, as text. KeyError naming close keys.")
      .def("check", &Scenario::check,
           "Everything a run checks before it simulates (keys, values, recorded names, the model's structure, the "
           "solver options), without running. Raises UsageError.")
      .def("run", &Scenario::run, py::arg("out") = py::none(), py::arg("check") = true,
           "Runs it (the GIL is released meanwhile) and returns a Result. With out, writes out/results.csv and "
           "out/summary.json like `fchps run --out`. A run that does not end ok raises RunError carrying the partial "
           "result, unless check=False.")
      .def("__repr__", [](const Scenario& s) {
        return "<fchps.Scenario " + s.target().name + " (" + s.target().kind_name() + ")>";
      });

  m.def(
      "run",
      [](const std::string& target, const py::object& sets, const std::optional<std::vector<std::string>>& record,
         const std::optional<std::string>& out, bool check) {
        return checked(run_request(make_request(target, sets, record, out)), check);
      },
      py::arg("target"), py::arg("set") = py::none(), py::arg("record") = py::none(), py::arg("out") = py::none(),
      py::arg("check") = true,
      "run(target, set=None, record=None, out=None, check=True) -> Result: one run, exactly as `fchps run target "
      "--set key=value ... [--record ...] [--out out]`. Bad input raises UsageError (or ModelError) before anything "
      "runs; a run that does not end ok raises RunError carrying the partial result unless check=False. The GIL is "
      "released while the solver runs.");
  m.def(
      "check",
      [](const std::string& target, const py::object& sets, const std::optional<std::vector<std::string>>& record) {
        RunRequest r = make_request(target, sets, record, std::nullopt);
        py::gil_scoped_release release;
        check_run(r);
      },
      py::arg("target"), py::arg("set") = py::none(), py::arg("record") = py::none(),
      "Checks a run without running it (every key, value, recorded name, the structure, the solver options); raises "
      "UsageError naming the problem.");

  m.def("robustness", &robustness, py::arg("scenario") = "sim1", py::arg("set") = py::none(),
        py::arg("out") = "results/robustness", py::arg("quiet") = false,
        "Table 2 (the filter's sensitivity to its model's parameters), as `fchps robustness`: plans, runs what is not "
        "done yet (restartable), merges and writes the report into out. Returns a dict: status (0 when every run is "
        "ok), out, table (a dict per row: parameter, variation, paper_e_pct2, e_pct2, first_order_pct2, integral_s, "
        "max_difference, status) and combinations (the four c_smax rows).");
  m.def("tune", &tune_study, py::arg("scenario") = "step-30-35", py::arg("algorithm") = "sga",
        py::arg("generations") = 10, py::arg("population") = 20, py::arg("seed") = 1u, py::arg("set") = py::none(),
        py::arg("out") = "results/tune", py::arg("log10_q_I") = std::pair<double, double>(-2, 4),
        py::arg("log10_q_soc") = std::pair<double, double>(-4, 2), py::arg("penalty") = 1e3,
        py::arg("compare_paper") = true, py::arg("plot") = true, py::arg("quiet") = false,
        "The Q/R tuning of the LQ power split, as `fchps tune`: a genetic algorithm (sga) or CMA-ES over (log10 "
        "q_I_conv, log10 q_soc) with R = 1e6, the cost int (lambda_O2 - 2)^2 dt of the scenario. Writes history.csv, "
        "evaluations.csv and best.json into out (restartable). Returns a dict: best {log10_q_I, log10_q_soc, cost}, "
        "history (per generation), paper_cost, evaluations, simulations, penalised, wall_time_s, out.");
  m.def("sweep_plan", &sweep_plan, py::arg("study"), py::arg("out"), py::arg("scenario") = "",
        py::arg("set") = py::none(), py::arg("vary") = py::none(), py::arg("seeds") = 1,
        "Plans a sweep, as `fchps sweep plan`: study 'robustness' or 'grid' (vary={key: [v1, v2, ...]}, the Cartesian "
        "product; seeds > 1 repeats each point with noise.seed = 1..seeds). Every item is checked, then the manifest "
        "is written to out. Returns a dict: manifest, study, items (the ids).");
  m.def("sweep_run", &sweep_run, py::arg("manifest"), py::arg("shard") = 0, py::arg("shards") = 1,
        py::arg("quiet") = false,
        "Runs shard `shard` of `shards` of a plan, as `fchps sweep run --shard i/n`, skipping finished rows. Returns "
        "a dict: ran, skipped, failed.");
  m.def("sweep_merge", &sweep_merge, py::arg("manifest"), py::arg("quiet") = false,
        "Joins a plan's rows, as `fchps sweep merge` (writes the merged CSV and the study's report). Returns a dict: "
        "status (0 when every planned run has an ok row), rows (one dict per planned item, in plan order; a missing "
        "one has status 'missing'), missing, failed, csv.");
}
