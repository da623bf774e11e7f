// The fuel cell hybrid power system of Di Domenico, Speltino and Fiengo
// (2010), Fig. 1 and Fig. 2, as one schematic of library parts:
//
//   fc (9-state PEM system) --p,n--> converter (averaged DC/DC, eqs. 13-14)
//   converter.out --conv_current--> bus <--battery_current-- battery (28s P2D pack)
//   bus --> load (constant power P_load = v_batt I_load, from `demand`)
//   air_ctrl:   I_st, W_cp -> v_cm                   (eqs. 2, 16 + PI, §2.1)
//   power_ctrl: I_conv, ekf.soc; P_load, v_st -> D   (LQ, eqs. 17-26, §2.2)
//   ekf:        battery current and voltage -> soc   (EKF on the SPM, §1.2)
//
// Instance names are the paper's: fc, converter, battery, load, air_ctrl,
// power_ctrl, ekf. Measured signals pass through optional noise blocks
// (sim2). Model errors of the filter and the controller (Fig. 6) are applied
// to their own model copies, never to the plant. Registered as the system
// "fchps"; the paper's scenarios are files (systems/scenarios/sim1.toml, ...).
#pragma once

#include <memory>

#include "fchps/components/battery/paper_filter.hpp"
#include "fchps/components/hybrid/power_split_controller.hpp"
#include "fchps/framework/registry.hpp"
#include "fchps/systems/hybrid_parts.hpp"

namespace fchps {

struct FchpsConfig {
  LoadProfile load;
  double soc0 = 0.5;                     // battery.cell.soc0: the plant's start
  battery::P2DMesh mesh{};               // battery.n_neg, ...: the plant's cell mesh
  double inductance_H = 1.0;             // converter.L_H, also the controller's model's
  hybrid::PowerSplitDesign power_ctrl;   // power_ctrl.*
  battery::SocFilterDesign ekf;          // ekf.*
  MeasurementNoise noise;                // noise.*
  battery::CellModelErrors model_error;  // model_error.*: of the filter's and the controller's models
  double cost_from_s = 0.0;              // metric.cost_from_s: start of int (lambda_O2 - 2)^2 dt
};
const Fields<FchpsConfig>& fchps_fields();

// The schematic alone, and with its solver start, outputs and roles.
// With `given`, refusals (a controller design or a warm start that fails)
// name where the settings they read were given.
std::unique_ptr<Component> build_fchps(const FchpsConfig& config, const GivenValues* given = nullptr);
SystemBuild fchps_system(const FchpsConfig& config, const GivenValues* given = nullptr);

void register_fchps(SystemRegistry& registry);

}  // namespace fchps
