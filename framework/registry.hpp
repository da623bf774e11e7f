// Registries: component types and systems by name, so that a text file, a
// command line or Python can build anything the C++ library can.
//
// A component type is a factory with declared structural arguments (mesh
// sizes, tables, counts, a named variant: what must be known before the
// component exists); its parameters are set afterwards by key like any
// other. A system is a schematic (a builder) with declared settings; it
// returns the model, the solver options it wants, the outputs worth
// recording and the roles its signals play, from which the summary figures
// and the plots are derived. Nothing else branches on a system's name.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fchps/framework/recorder.hpp"
#include "fchps/framework/settings.hpp"
#include "fchps/framework/solver.hpp"

namespace fchps {

// ---------------------------------------------------------------- components
struct ComponentType {
  std::string name, help;
  std::vector<SettingSpec> arguments;  // structural: read before construction
  std::vector<std::string> required;   // parameters without a sensible default: a model file must give them
  // Builds `instance`, reading the arguments under `prefix` ("battery.") from `given`.
  std::function<std::unique_ptr<Component>(const std::string& instance, const GivenValues& given,
                                           const std::string& prefix)>
      make;
  // Argument sets (key, command-line text) the library's generic tests build besides the defaults.
  std::vector<std::vector<std::pair<std::string, std::string>>> examples;
};

// A maker for a type built as T(instance, args...): make_as<Resistor>(1.0).
template <class T, class... A>
auto make_as(A... args) {
  return [=](const std::string& instance) -> std::unique_ptr<Component> { return std::make_unique<T>(instance, args...); };
}

class ComponentRegistry {
 public:
  using Maker = std::function<std::unique_ptr<Component>(const std::string& instance)>;
  // A type without structural arguments.
  ComponentType& add(std::string name, std::string help, Maker make, std::vector<std::string> required = {});
  // A type whose construction reads an argument struct with declared fields.
  template <class Args, class Make>
  ComponentType& add(std::string name, std::string help, Fields<Args> fields, Make make,
                     std::vector<std::string> required = {}) {
    auto specs = fields.specs();
    auto build = [fields = std::move(fields), make = std::move(make)](
                     const std::string& instance, const GivenValues& given,
                     const std::string& prefix) -> std::unique_ptr<Component> {
      Args args;
      fields.read(given, args, prefix);
      return make(instance, args);
    };
    return insert({std::move(name), std::move(help), std::move(specs), std::move(required), std::move(build), {}});
  }
  const ComponentType* find(const std::string& name) const;
  const ComponentType& at(const std::string& name) const;  // SettingError naming close types
  const std::deque<ComponentType>& types() const { return types_; }
  std::vector<std::string> names() const;

 private:
  ComponentType& insert(ComponentType type);
  std::deque<ComponentType> types_;  // stable references for add(...).examples
};

// ---------------------------------------------------------------- systems
// What a finished run offers the figures.
struct RunData {
  const Recorder& recorder;
  const Simulation& simulation;
};
using Figures = std::vector<std::pair<std::string, double>>;
using FigureRule = std::function<void(const RunData&, Figures&)>;

// The roles a system's signals play, by name ("lambda_O2" -> {"fc.lambda_O2"},
// "bus.in" -> {"converter.P_out", "battery.P"}): the vocabulary is the
// systems' (systems/figures.hpp); the framework only carries it.
using Roles = std::vector<std::pair<std::string, std::vector<std::string>>>;

struct SystemBuild {
  std::unique_ptr<Component> model;
  SolverOptions options;             // the system's defaults; run.* settings override them
  std::vector<std::string> record;   // outputs worth recording (names or globs)
  // Columns computed from several parts (a C++ system's own post-processing;
  // a quantity of one part is that part's observable instead).
  std::function<std::vector<Recorder::Derived>(const Assembly&)> derived;
  Roles roles;
  std::vector<std::string> needs;    // columns the figures read: recorded whatever the user asks for
  std::vector<FigureRule> figures;   // summary figures, after the run
  // True for a test bench whose stop request is its intended end (a
  // discharge to its cut-off); otherwise a stop before t_end is a
  // protective stop, reported as such.
  bool stop_ends_run = false;
  // Checks of the start across settings and parameters (a discharge whose
  // cut-off lies above the cell's start voltage), run once every given
  // value is set and before anything runs: a SettingError naming the key and
  // where it was given refuses the run.
  std::vector<std::function<void(const Component& model, const GivenValues& given)>> start_checks;
  std::vector<SettingRow> settings;  // the system's settings with the values used
};

struct SystemType {
  std::string name, help;
  std::vector<SettingSpec> settings;  // declared: listed without building
  std::function<SystemBuild(const GivenValues&)> build;
};

class SystemRegistry {
 public:
  // `build(config, given)` assembles the system from its settings; the
  // registry reads them (and records their values) first.
  template <class Config, class Build>
  SystemType& add(std::string name, std::string help, Fields<Config> fields, Build build) {
    auto specs = fields.specs();
    auto make = [fields = std::move(fields), build = std::move(build)](const GivenValues& given) {
      Config config;
      fields.read(given, config);
      SystemBuild b = build(config, given);
      b.settings = fields.rows(config, given);
      return b;
    };
    return insert({std::move(name), std::move(help), std::move(specs), std::move(make)});
  }
  const SystemType* find(const std::string& name) const;
  const SystemType& at(const std::string& name) const;
  const std::deque<SystemType>& systems() const { return systems_; }

 private:
  SystemType& insert(SystemType type);
  std::deque<SystemType> systems_;
};

}  // namespace fchps
