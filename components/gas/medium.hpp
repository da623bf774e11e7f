// The gas medium of the reactant-flow parts: the four species, their molar
// masses and the saturation pressure of water vapour (three correlations);
// the gas constant is physical_constants.hpp's.
// Facts of physics and of the correlations' authors, nothing of a fuel cell
// configuration: the values of a particular model (Pukrushpan et al.'s
// volumes, temperatures, air properties) are passed to the parts by whoever
// builds them (components/fuelcell/fuel_cell_system.hpp).
// § are sections of docs/references/fuel-cell.md.
#pragma once

#include <cmath>

#include "fchps/components/physical_constants.hpp"
#include "fchps/framework/scalar.hpp"

namespace fchps::gas {

enum Species : int { O2 = 0, N2 = 1, H2 = 2, H2O = 3 };
inline constexpr int kSpecies = 4;
inline constexpr const char* kSpeciesName[kSpecies] = {"O2", "N2", "H2", "v"};

// Molar masses of O2, N2, H2 and water vapour [kg/mol] (§1.2).
inline constexpr double kMolarMass[kSpecies] = {32e-3, 28e-3, 2.016e-3, 18.02e-3};

// ---------------------------------------------------------------- water saturation pressure
// The correlations of §1.13 (the choice is a parameter of the model built).
enum class SaturationPressure {
  NguyenWhite,     // "nguyen-white": Nguyen and White 1993; 47.31 kPa at 80 C, 3.23 kPa at 25 C
  BookPolynomial,  // "book-polynomial": Pukrushpan et al.'s log10 polynomial as printed; 42.67 / 2.81 kPa (~10 % low)
  CCPS,            // "ccps": the Laboratory-CCPS code's 47.373 / 3.17395 kPa at 80 / 25 C
};

// Nguyen-White: log10(p/atm) = -2.1794 + 0.02953 t - 9.1837e-5 t^2 + 1.4454e-7 t^3, t in deg C.
template <class T>
T p_sat_nguyen_white(const T& temperature_K) {
  const T t = temperature_K - 273.15;
  const T log10_atm = -2.1794 + 0.02953 * t - 9.1837e-5 * t * t + 1.4454e-7 * t * t * t;
  return 101325.0 * exp(2.302585092994046 * log10_atm);
}
// The book's polynomial as printed: log10(p/kPa) = -1.69e-10 T^4 +
// 3.85e-7 T^3 - 3.39e-4 T^2 + 0.143 T - 20.92, T in K (42.67 kPa at 80 C).
template <class T>
T p_sat_book_polynomial(const T& temperature_K) {
  const T& x = temperature_K;
  const T log10_kPa = (((-1.69e-10 * x + 3.85e-7) * x - 3.39e-4) * x + 0.143) * x - 20.92;
  return 1000.0 * exp(2.302585092994046 * log10_kPa);
}
// Laboratory-CCPS hard-codes p_sat at the two temperatures the model uses
// (§1.13): 47373 Pa at 80 C (T_st) and 3173.95 Pa at 25 C (T_atm). Between and
// around them, ln p linear in 1/T (Clausius-Clapeyron) through both values,
// so that the variant also answers at other temperatures (within 2 % of
// Nguyen-White over 20-90 C; CCPS's own 25 C value is 1.7 % below it).
template <class T>
T p_sat_ccps(const T& temperature_K) {
  constexpr double T1 = 353.15, p1 = 47373.0, T2 = 298.15, p2 = 3173.95;
  const double slope = std::log(p1 / p2) / (1.0 / T2 - 1.0 / T1);  // latent heat / R_v [K]
  return p1 * exp(slope * (1.0 / T1 - 1.0 / temperature_K));
}
// Water saturation pressure [Pa] by the chosen correlation.
template <class T>
T p_sat(SaturationPressure correlation, const T& temperature_K) {
  using C = SaturationPressure;
  switch (correlation) {
    case C::BookPolynomial: return p_sat_book_polynomial(temperature_K);
    case C::CCPS: return p_sat_ccps(temperature_K);
    case C::NguyenWhite: break;
  }
  return p_sat_nguyen_white(temperature_K);
}

}  // namespace fchps::gas
