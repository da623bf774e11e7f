// Parameter set "pukrushpan2004": configuration B1 of
// docs/references/fuel-cell.md (section numbers below refer to it).
// This is the one home of every constant of the 9-state reactant-flow model;
// FuelCellSystem passes them to the generic gas parts, which then own them
// as Parameters (settable by path, e.g. "fc.ca_out.k"). The items the
// reference leaves uncertain are named choices (end of this file).
#pragma once

#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include "fchps/components/gas/compressor_map.hpp"
#include "fchps/components/gas/medium.hpp"
#include "fchps/framework/model.hpp"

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
inline constexpr double eta_cp = 0.8;   // compressor efficiency (B1: the book's maximum, erratum 3)
inline constexpr double eta_cp_ccps = 0.7;  // the Laboratory-CCPS port's constant (B3, erratum 3)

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
inline constexpr double p_H2_tank = 5e5;  // H2 supply pressure [Pa]: names the gas only, the valve law ignores it (§1.9)
// The gas constant inside the return-manifold nozzle's sqrt(R T): the
// universal one, not the air's R_a (§1.8, erratum 6).
inline constexpr double R_nozzle = kGasConstant;  // [J/(mol K)]

// §1.3 the compressor map's regression coefficients, highest power first.
inline constexpr gas::CompressorMap compressor_map = {
    {-3.69906e-5, 2.70399e-4, -5.36235e-4, -4.63685e-5, 2.21195e-3},           // Phi_max(M)
    {1.76567, -1.34837, 2.44419},                                               // beta(M)
    {-9.78755e-3, 0.10581, -0.42937, 0.80121, -0.68344, 0.43331}};              // Psi_max(M)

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

// ---------------------------------------------------------------- named choices
// The uncertain items (§1.13, §4 errata 3-4) as named alternatives; the
// defaults of Choices are B1, so every part built without a choice is B1.
//
// Water saturation pressure p_sat(T) (§1.13): the gas medium's correlations
// (components/gas/medium.hpp); B1 takes Nguyen-White.
using SaturationPressure = gas::SaturationPressure;
// Compressor isentropic efficiency (§1.3, erratum 3). The book's map eta(W, PR)
// was not recovered, so the alternatives are the ports' constants:
enum class CompressorEfficiency {
  Max,   // "max-0.8": B1, the book's maximum efficiency (an unnamed MATLAB port)
  CCPS,  // "ccps-0.7": the Laboratory-CCPS port (B3; fits v_cm = 164 V => lambda = 2 better)
};
struct Choices {
  SaturationPressure p_sat = SaturationPressure::NguyenWhite;
  CompressorEfficiency eta_cp = CompressorEfficiency::Max;
};

constexpr double compressor_efficiency(CompressorEfficiency c) {
  return c == CompressorEfficiency::CCPS ? eta_cp_ccps : eta_cp;
}
// The compressor's constants (§1.2, §1.3) with the efficiency chosen.
constexpr gas::CompressorConstants compressor_constants(CompressorEfficiency c = Choices{}.eta_cp) {
  return {d_c, compressor_efficiency(c), C_p, gamma, R_a, rho_a};
}

// Names for the command line and for errors, in enum order; the first is B1's.
template <class E> struct ChoiceNames;
template <> struct ChoiceNames<SaturationPressure> {
  static constexpr const char* what = "water saturation-pressure correlation";
  static constexpr std::array<const char*, 3> names = {"nguyen-white", "book-polynomial", "ccps"};
};
template <> struct ChoiceNames<CompressorEfficiency> {
  static constexpr const char* what = "compressor efficiency";
  static constexpr std::array<const char*, 2> names = {"max-0.8", "ccps-0.7"};
};

template <class E> const char* name_of(E choice) { return ChoiceNames<E>::names[static_cast<std::size_t>(choice)]; }

// "0 nguyen-white (B1), 1 book-polynomial, 2 ccps": what an error lists.
template <class E> std::string known_choices() {
  std::string s;
  const auto& names = ChoiceNames<E>::names;
  for (std::size_t k = 0; k < names.size(); ++k)
    s += (k ? ", " : "") + std::to_string(k) + " " + names[k] + (k == 0 ? " (B1)" : "");
  return s;
}

// The choice called `name`; ModelError listing the known ones otherwise.
template <class E> E choice_named(const std::string& name) {
  const auto& names = ChoiceNames<E>::names;
  for (std::size_t k = 0; k < names.size(); ++k)
    if (name == names[k]) return static_cast<E>(k);
  throw ModelError(std::string("unknown ") + ChoiceNames<E>::what + " '" + name + "'; known: " + known_choices<E>());
}

// The choice by its number (scenario settings are numbers); ModelError
// listing the known ones for anything else.
template <class E> E choice_at(double index) {
  const auto n = ChoiceNames<E>::names.size();
  if (!(index >= 0 && index < static_cast<double>(n) && index == std::floor(index))) {
    std::ostringstream msg;
    msg << "no " << ChoiceNames<E>::what << " number " << index << "; known: " << known_choices<E>();
    throw ModelError(msg.str());
  }
  return static_cast<E>(static_cast<std::size_t>(index));
}

}  // namespace fchps::fuelcell::pukrushpan2004
