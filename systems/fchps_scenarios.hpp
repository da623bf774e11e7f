// FCHPS scenarios from human-edited TOML files (systems/scenarios/*.toml):
// the load profile, the start, the controller and filter settings, noise
// and model errors, with the unit in each key name. Every key is read and
// checked; an unknown key or one without its unit is an error naming the
// file, the line and the nearest known key. Scalar keys can be overridden
// from the command line by their dotted name (`--set battery.soc0=0.6`).
#pragma once

#include <string>
#include <vector>

#include "framework/scenario_file.hpp"
#include "systems/fchps_system.hpp"
#include "systems/scenarios.hpp"

namespace fchps {

struct FchpsRun {
  std::string system = "fchps";  // fchps | fc-supercap
  std::string description;
  FchpsConfig config;
  double t_end_s = 500.0, output_interval_s = 0.5, rtol = 1e-6, atol = 1e-8;
  double cost_from_s = 0.0;  // start of the lambda_O2 cost integral
};

// Reads every key of the file (then rejects unknown ones) into a run.
FchpsRun read_fchps_run(const ScenarioFile& file);

// A Scenario for the file at `path`, named after the file (sim1.toml -> sim1).
Scenario fchps_file_scenario(const std::string& path);

// The directory of the bundled scenario files ($FCHPS_SCENARIO_DIR, or the
// source tree's systems/scenarios).
std::string fchps_scenario_dir();

}  // namespace fchps
