// Parameter set "pukrushpan2004": configuration B1 of
// /work/shared/reference/fuel-cell.md (section numbers below refer to it).
// This is the one home of every constant of the 9-state reactant-flow model;
// components take these as constructor defaults and then own them as
// Parameters (settable by path, e.g. "fc.ca_out.k").
#pragma once

namespace fchps::fuelcell::pukrushpan2004 {

// §1.2 stack
inline constexpr double n_cells = 381;          // cells in series
inline constexpr double A_fc_cm2 = 280;         // active area [cm^2]
inline constexpr double t_m_cm = 0.01275;       // membrane thickness [cm]
inline constexpr double rho_m_dry = 0.002;      // membrane dry density [kg/cm^3]
inline constexpr double M_m_dry = 1.1;          // membrane dry equivalent weight [kg/mol]
inline constexpr double T_st = 353.15;          // stack temperature [K]
inline constexpr double lambda_m_voltage = 14;  // membrane water content in sigma_m (§1.2, erratum 7)
// §1.11 voltage
inline constexpr double i_max = 2.2;  // [A/cm^2]
inline constexpr double c1 = 10, c3 = 2;
inline constexpr double b11 = 0.005139, b12 = 0.00326, b2 = 350;  // b2 [K]

// §1.2 volumes [m^3]
inline constexpr double V_sm = 0.02, V_ca = 0.01, V_an = 0.005, V_rm = 0.005;
// §1.2 restrictions
inline constexpr double k_sm_out = 0.3629e-5;  // supply-manifold outlet orifice [kg/(s Pa)]
inline constexpr double k_ca_out = 0.2177e-5;  // cathode outlet orifice [kg/(s Pa)]
inline constexpr double C_D_rm = 0.0124;       // return-manifold throttle discharge coefficient
inline constexpr double A_T_rm = 0.002;        // return-manifold throttle area [m^2]
inline constexpr double K1 = 2.1e-6;           // anode valve gain [kg/(s Pa)] (erratum 5)
inline constexpr double K2 = 0.94;             // anode valve pressure ratio

// §1.2 compressor and motor
inline constexpr double d_c = 0.2286;   // compressor diameter [m]
inline constexpr double J_cp = 5e-5;    // shaft inertia [kg m^2] (erratum 2: kept at the book value)
inline constexpr double k_t = 0.0153;   // [N m/A]
inline constexpr double k_v = 0.0153;   // [V s/rad]
inline constexpr double R_cm = 0.82;    // [Ohm]
inline constexpr double eta_cm = 0.98;  // motor mechanical efficiency
inline constexpr double eta_cp = 0.8;   // compressor efficiency (B1, erratum 3)

// §1.2 ambient and air
inline constexpr double p_atm = 101325;   // [Pa]
inline constexpr double T_atm = 298.15;   // [K]
inline constexpr double phi_atm = 0.5;    // ambient relative humidity
inline constexpr double y_O2_atm = 0.21;  // O2 mole fraction of dry air
inline constexpr double gamma = 1.4;      // ratio of specific heats of air
inline constexpr double C_p = 1004;       // [J/(kg K)]
inline constexpr double R_a = 286.9;      // air gas constant [J/(kg K)]
inline constexpr double rho_a = 1.23;     // air density of the normalised compressor flow [kg/m^3]
inline constexpr double phi_des = 1.0;    // cathode humidifier set-point (§1.6)
inline constexpr double phi_an_in = 1.0;  // anode inlet relative humidity at T_st and p_an (§1.9)

// §2: states at the B1 reference point (191 A, 164 V), used as start values so
// that the steady-state Newton starts close to its solution.
namespace reference_state {
inline constexpr double m_O2 = 2.2026e-3, m_H2 = 0.60256e-3, m_N2 = 13.712e-3;  // [kg]
inline constexpr double omega_cp = 8446.6;                                      // [rad/s]
inline constexpr double p_sm = 226596, m_sm = 40.040e-3;                         // [Pa], [kg]
inline constexpr double m_w_an = 1.1107e-3;                                      // [kg]
inline constexpr double m_w_ca = 4.0e-3;  // [kg] any value above m_v,max,ca = 2.9 g (liquid present, §1.14)
inline constexpr double p_rm = 184732;    // [Pa]
}  // namespace reference_state

}  // namespace fchps::fuelcell::pukrushpan2004
