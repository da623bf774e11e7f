// Named scenarios the command line knows: a model builder, solver options
// and what to record. Systems are built here from components and
// connections only, like schematics.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "framework/solver.hpp"

namespace fchps {

struct Scenario {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Component>()> build;
  SolverOptions options;
  std::vector<std::string> record;  // variable names or globs
};

const std::vector<Scenario>& scenarios();
const Scenario& find_scenario(const std::string& name);  // ModelError with close names

// Example systems (examples.cpp), also used by tests.
std::unique_ptr<Component> build_rc_charge();
std::unique_ptr<Component> build_rlc_step();
std::unique_ptr<Component> build_rc_sampled_pi();
std::unique_ptr<Component> build_supercap_bus();

}  // namespace fchps
