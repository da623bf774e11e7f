// The solver options as settings (run.t_end_s, run.rtol, ...): declared once,
// with units and bounds, for files, the command line and Python alike. A
// system supplies the defaults (its own SolverOptions); these keys override.
#pragma once

#include "fchps/framework/settings.hpp"
#include "fchps/framework/solver.hpp"

namespace fchps {

// The options most runs differ in, the rest at their defaults: the one helper
// systems and tests build their options with.
SolverOptions solver_options(double t_end, double output_interval, double rtol = 1e-6, double atol = 1e-8);

// Keys relative to "run." (t_end_s, rtol, ...).
const Fields<SolverOptions>& solver_fields();

// Reads the run.* keys given into `options` and checks them together
// (t_end after t0, some tolerance): SettingError naming the key and origin.
void read_solver_settings(const GivenValues& given, SolverOptions& options);

}  // namespace fchps
