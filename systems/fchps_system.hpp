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
// (sim2). Model errors of the filter and the controller (Fig. 6) are
// applied to their own model copies, never to the plant.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "components/battery/p2d_cell.hpp"
#include "framework/recorder.hpp"
#include "framework/solver.hpp"

namespace fchps {

struct FchpsConfig {
  // Power request: piecewise constant, value power_W[k] from time_s[k].
  std::vector<double> load_time_s{0.0}, load_power_W{20e3};
  // Battery (plant): the paper's pack, 28 Smith cells in series, 10 Ah.
  double soc0 = 0.5;
  battery::P2DMesh mesh{};
  // Converter.
  double inductance_H = 1.0;
  // LQ power split.
  double soc_ref = 0.8, q_I_conv = 10.0, q_soc = 0.143, r_D = 1e6;
  double resolve_threshold = 0.01;  // relative move of P_load or v_st
  double D_min = 0.05, D_max = 0.95;
  // EKF.
  double ekf_sample_time_s = 1.0;
  double ekf_soc0 = 0.5;          // the filter's initial estimate
  double ekf_sigma_soc0 = 0.1;    // its standard deviation
  double ekf_sigma_v_V = 5e-3;    // cell-voltage measurement noise (filter design)
  double ekf_q_theta = 1e-10;     // process-noise intensity per radial node [1/s]
  double ekf_model = 1;           // 1: SPMe (spme.hpp; docs/fchps.md), 0: SPM with anode lag (spm.hpp)
  // Measurement noise actually added to the measured signals (sim2): 0 = off.
  double noise_current_A = 0.0, noise_voltage_V = 0.0, noise_flow_kg_s = 0.0;
  double noise_sample_time_s = 0.1;
  double noise_seed = 1;
  // Relative error on c_smax_p, c_smax_n, D_s_n, D_s_p, a_s_n, a_s_p of the
  // filter's and the controller's models (Fig. 6); 0 = nominal. Each
  // parameter's own error multiplies on top (the robustness study, Table 2,
  // which also perturbs the plate area A).
  double model_error = 0.0;
  double error_c_smax_p = 0.0, error_c_smax_n = 0.0, error_D_s_n = 0.0, error_D_s_p = 0.0;
  double error_a_s_p = 0.0, error_a_s_n = 0.0, error_area = 0.0;
  // Robustness study (Table 2): a second, nominal filter on the same
  // measurements beside the (perturbed) one in the loop, and eq. (27) as the
  // state soc_error_cost.y = int (soc_nominal - soc_loop)^2 dt.
  double nominal_shadow_filter = 0.0;  // 1 = on
  // Table 2 to first order: the nominal filter again on Dual<6>, giving
  // d soc_hat / d ln p for its six parameters (ekf_sensitivity.dsoc_dln_<p>)
  // and soc_sensitivity_cost_<p>.y = int (d soc_hat / d ln p)^2 dt.
  double soc_sensitivity = 0.0;  // 1 = on
};

std::unique_ptr<Component> build_fchps(const FchpsConfig& config);

// A second topology from the same parts: an ultracapacitor bank in place
// of the battery, the power split by a cascade of PIs (bank voltage ->
// converter current -> duty cycle). Uses the load, converter, air-flow and
// noise settings of FchpsConfig.
struct SupercapConfig {
  double capacitance_F = 30.0, esr_Ohm = 0.01, v_ref_V = 105.0;
  double kp_v_A_per_V = 6.0, ki_v_A_per_Vs = 0.3, I_max_A = 600.0;  // outer loop, ~0.2 rad/s with 30 F
  double kp_i_per_A = 0.004, ki_i_per_As = 0.01;                     // inner loop, ~1 rad/s with 1 H at 250 V
};
std::unique_ptr<Component> build_fc_supercap(const FchpsConfig& config, const SupercapConfig& supercap);

// Steady start: the fuel cell's 8 equilibrating states, the converter
// current and the controllers' integrals; the battery starts uniform at soc0.
std::vector<std::string> fchps_steady_states(const std::string& system = "fchps");

// Solver options of an FCHPS run: steady start, warm-started from the fuel
// cell system alone at the first load (its steady state at I_st = P_load /
// v_st, by fixed point on v_st), which the coupled Newton would not find
// from the book's 191 A reference state.
SolverOptions fchps_options(const FchpsConfig& config, double t_end_s, double output_interval_s,
                            const std::string& system = "fchps");

// Post-processed output columns: load.P, battery.P, converter.P_out,
// battery.soc_solid_min/max (cathode solid concentrations as SOC).
std::vector<Recorder::Derived> fchps_columns(const Assembly& assembly);

// Recorded variables of results.csv.
std::vector<std::string> fchps_record();

// Figures for summary.json (plateau ends are the load steps and t_end).
std::vector<std::pair<std::string, double>> fchps_summary(const Recorder& r, const Simulation& sim,
                                                          const FchpsConfig& config, double cost_t0_s);

// The same for the ultracapacitor topology (supercap.P, supercap.v, ...).
std::vector<Recorder::Derived> fc_supercap_columns(const Assembly& assembly);
std::vector<std::string> fc_supercap_record();
std::vector<std::pair<std::string, double>> fc_supercap_summary(const Recorder& r, const Simulation& sim,
                                                                const FchpsConfig& config);

}  // namespace fchps
