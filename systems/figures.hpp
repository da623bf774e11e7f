// Summary figures derived from the roles a system declares for its signals,
// so that a built-in schematic and a model file with the same roles get the
// same figures, and no code reads a hard-coded column name.
//
// The roles (each names recorded columns, observables or parts):
//   bus.in.<label>, bus.out.<label>        powers into / out of a bus [W]
//                                          -> bus_power_balance_max_rel_error
//   lambda_O2                              the oxygen excess ratio [1] -> lambda_O2_min, lambda_O2_max
//   plateaus                               a part whose time events split the run (a load profile)
//                                          -> lambda_O2_plateau_end_<k>
//   hydrogen.current                       a PEM stack's current [A] (pukrushpan2004 stack)
//                                          -> hydrogen_consumed_kg
//   cost, cost.from_s                      an integral state, and the time it counts from [s]
//                                          -> lambda_cost = cost(end) - cost(from_s)
//   energy.in.<label>, energy.out.<label>  powers [W] -> energy_<label>_J
//   energy.stored.<label>                  stored energies [J]
//                                          -> energy_balance_rel_error
//   soc, soc.estimate                      the true SOC and its estimate [1]
//                                          -> soc_start, soc_final, ekf_soc_final, ekf_soc_error_max
//   discharge.current, discharge.voltage   a discharge's current [A] and voltage [V]
//                                          -> capacity_Ah, v_start_V, v_end_V, t_cutoff_s
//   final.<name>                           a column -> <name> = its last value
//   spread.<name>                          columns or globs (cells of a string) -> <name>_spread_final,
//                                          <name>_spread_max (max - min across them, at the end and at worst)
//   counter.<name>                         a discrete state ("power_ctrl.solves") -> <name> at the end
// and always real_time_factor. A role a figure needs but the system lacks
// simply gives no figure.
#pragma once

#include <string>
#include <vector>

#include "fchps/framework/registry.hpp"

namespace fchps {

// Appends the figure rules of `roles` to `build.figures` and the columns
// they read to `build.needs`. Throws SettingError for an unknown role.
void add_role_figures(SystemBuild& build);

// A role's names ("" if it has none / throws if it has several, when one is asked for).
const std::vector<std::string>* role(const Roles& roles, const std::string& name);

// Known role names and prefixes (for messages).
const std::vector<std::string>& known_roles();

}  // namespace fchps
