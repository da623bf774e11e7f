// Model files: a topology composed from the component library in a TOML
// file, with no C++ and no rebuild. A model file is a system like the
// built-in ones: `fchps run my-model.toml`, `info`, sweeps and tune take it.
//
//   [model]
//   description = "10 V charging 1 mF through 1 kOhm"
//   connect = [["source.p", "r.p"], ["r.n", "c.p"], ["c.n", "source.n"], ["source.n", "ground.p"]]
//   record = ["c.v", "r.p.i"]        # outputs (names or globs of variables and observables)
//   ports = { p = "r.p" }            # outer ports, when the file is a part of another
//
//   [source]                         # an instance: its name, its library type ...
//   type = "electrical.ConstantVoltage"
//   V_V = 10.0                       # ... its parameters by key, the unit in the name
//
//   [fc]                             # a sub-system from another model file
//   model = "fuel-cell-system.toml"  # (relative to this file)
//
//   [roles]                          # what the signals are, for the summary figures
//   lambda_O2 = "fc.lambda_O2"       # (systems/figures.hpp)
//
//   [run]                            # solver settings (run.*) and the start:
//   t_end_s = 5.0                    # warm_start = { fuel_cell = "fc", power_W = 20e3 }
//
// Instances are built in file order through the component registry (their
// structural arguments are read under "<instance>."); everything else in an
// instance's table is a parameter, applied like `--set`. Every mistake is
// refused with file:line before anything is solved: an unknown type or key
// (with the nearest), a key in the wrong unit, a missing required parameter,
// an unknown port, ports of different kinds, two outputs on one signal, an
// input nobody drives, a physical pin left unconnected, a network without a
// ground.
#pragma once

#include <string>

#include "fchps/framework/registry.hpp"

namespace fchps {

// True when the file is a model file (it has a [model] table).
bool is_model_file(const std::string& path);

// Builds the system of a model file. `given` holds the file's own leaves
// and any command-line overrides (given after them); the sub-models'
// leaves are added where absent. Throws SettingError naming file:line.
SystemBuild build_model_file(const std::string& path, GivenValues& given);

// The model file's leaves as given values (origins "path:line").
void give_model_file(const std::string& path, GivenValues& given);

}  // namespace fchps
