// Parts every hybrid power system of this library shares: the load profile
// as settings, the measured signals (optionally through seeded noise), the
// air-flow control of the fuel cell (§2.1), the lambda_O2 cost and the
// solver start of a system that contains the fuel cell.
#pragma once

#include <string>
#include <vector>

#include "fchps/components/fuelcell/fuel_cell_system.hpp"
#include "fchps/framework/registry.hpp"
#include "fchps/framework/settings.hpp"

namespace fchps {

// Power request: piecewise constant, power_W[k] from time_s[k].
struct LoadProfile {
  std::vector<double> time_s{0.0}, power_W{20e3};
};
const Fields<LoadProfile>& load_fields();  // time_s, power_W (with their checks)

// Measurement noise added to the measured signals (sim2): 0 = off.
struct MeasurementNoise {
  double current_A = 0.0, voltage_V = 0.0, flow_kg_s = 0.0;
  double sample_time_s = 0.1;
  int seed = 1;
};
const Fields<MeasurementNoise>& noise_fields();

// `signal`, or the output of a sampled, interpolated Gaussian noise block
// named `name` on it when sigma > 0 (seed * 1000 + stream: one stream per sensor).
Port& measured(Composite& sys, Port& signal, const std::string& name, double sigma, const MeasurementNoise& noise,
               int stream);

// The air-flow controller of §2.1 on a fuel cell system: I_st, W_cp -> v_cm.
void add_air_flow_control(Composite& sys, fuelcell::FuelCellSystem& fc, const MeasurementNoise& noise);

// J = int (lambda_O2 - 2)^2 dt, the figure of merit of the Q/R tuning, as a
// state: lambda_error (a SquaredDeviation), lambda_cost (an Integrator).
void add_lambda_cost(Composite& sys, fuelcell::FuelCellSystem& fc);

// A steady start for a system containing the fuel cell system `fc`: the
// fuel cell's equilibrating states plus `more`, warm-started from the fuel
// cell alone at the first load's current I_st = P_load / v_st (fixed point
// on v_st), which the coupled Newton would not find from the book's 191 A
// reference state.
// A fuel cell with no steady state at that load (its supply cannot feed
// it: a gas mass would go negative) is a ModelError naming the load.
SolverOptions fuel_cell_start(double first_load_W, std::vector<std::string> more);
// The same, refused (SettingError) at the origin of `key`, the setting that gave the first load.
SolverOptions fuel_cell_start(double first_load_W, std::vector<std::string> more, const GivenValues& given,
                              const std::string& key);

// The roles of a fuel cell system `fc` with a lambda cost: lambda_O2, hydrogen, cost.
void add_fuel_cell_roles(Roles& roles, const std::string& plateaus, double cost_from_s);

}  // namespace fchps
