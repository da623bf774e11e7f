// Named scenarios the command line knows: a model builder, solver options
// and what to record. Systems are built here from components and
// connections only, like schematics.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "framework/recorder.hpp"
#include "framework/solver.hpp"

namespace fchps {

// Scenario-level knobs (a C-rate, a start SOC) that choose how the model is
// built, as opposed to parameters of components: `--set c_rate=2`.
using Settings = std::map<std::string, double>;
struct ScenarioSetting {
  std::string name;
  double value;
  std::string unit, description;
  std::vector<std::string> names;  // named choices: `--set key=name` stands for the name's index
};

struct Scenario {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Component>(const Settings&)> builder;
  SolverOptions options;
  std::vector<std::string> record;  // variable names or globs
  std::vector<ScenarioSetting> settings;
  // Solver options that follow from the settings (t_end from a C-rate).
  std::function<void(const Settings&, SolverOptions&)> adjust;
  // Post-processed columns of results.csv (powers, extremes of a field).
  std::function<std::vector<Recorder::Derived>(const Assembly&)> columns;
  // Extra figures for summary.json (a delivered capacity).
  std::function<std::vector<std::pair<std::string, double>>(const Recorder&, const Simulation&, const Settings&)>
      summarize;

  // The settings' defaults with `overrides` applied (unknown names are errors).
  Settings resolve(const Settings& overrides = {}) const;
  std::unique_ptr<Component> build(const Settings& overrides = {}) const { return builder(resolve(overrides)); }
  SolverOptions options_for(const Settings& overrides = {}) const;
};

const std::vector<Scenario>& scenarios();
const Scenario& find_scenario(const std::string& name);  // ModelError with close names

// Example systems (examples.cpp), also used by tests.
std::unique_ptr<Component> build_rc_charge();
std::unique_ptr<Component> build_rlc_step();
std::unique_ptr<Component> build_rc_sampled_pi();
std::unique_ptr<Component> build_supercap_bus();

}  // namespace fchps
