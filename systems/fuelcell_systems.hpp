// Scenario builders for the PEM fuel cell reactant-flow system
// (components/fuelcell/fuel_cell_system.hpp).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fchps/components/fuelcell/pukrushpan2004.hpp"
#include "fchps/framework/assembly.hpp"
#include "fchps/framework/solver.hpp"

namespace fchps {

// FuelCellSystem `fc` delivering the constant current I_st [A] into a
// ConstantCurrent load, compressor motor at the constant voltage v_cm [V];
// `choices`: the uncertain items of the parameter set (default B1).
std::unique_ptr<Component> build_fc_steady(double I_st = 191.0, double v_cm = 164.0,
                                           fuelcell::pukrushpan2004::Choices choices = {});

// Stack current steps 100 -> 150 -> 191 -> 250 A at t = 0, 5, 10, 15 s
// (PiecewiseConstant -> SignalCurrent), v_cm from the feed-forward law
// v_cm = 20.16 + 0.712 I_st (the paper's eq. 16).
std::unique_ptr<Component> build_fc_step(fuelcell::pukrushpan2004::Choices choices = {});
inline const std::vector<double> kFcStepTimes = {0.0, 5.0, 10.0, 15.0};      // [s]
inline const std::vector<double> kFcStepCurrents = {100.0, 150.0, 191.0, 250.0};  // [A]

// Solver options for both: start at steady state of the 8 equilibrating
// states (fc.ca.m_w, liquid water, keeps its start value and grows).
SolverOptions fc_options(double t_end, double output_interval);
// The steady point alone: one output, at t0 (the steady start), then a tiny
// horizon that IDA needs for its start and nothing more is written.
// `--set output_interval=...` (with t_end) turns it back into a trajectory.
SolverOptions fc_steady_options();
// Every unknown of `fc` (by name) at the steady state of build_fc_steady at
// I_st [A] with v_cm from eq. (16): a warm start for systems that contain
// the fuel cell, whose coupled Newton would not find it from the book's
// 191 A reference state (SolverOptions::start_values).
std::vector<std::pair<std::string, double>> fc_steady_values(double I_st);
// The same at several currents on one model, built and assembled once (a
// fixed-point search for the current that draws a given power asks for a
// few): the load's I and the motor voltage are parameters set per call.
class FuelCellSteadyStates {
 public:
  FuelCellSteadyStates();
  std::vector<std::pair<std::string, double>> at(double I_st);

 private:
  std::unique_ptr<Component> model_;
  Assembly assembly_;
};
// Outputs worth recording.
std::vector<std::string> fc_record();

}  // namespace fchps
