// Physical constants, one home each, in SI units. A reference model that
// was checked against a code using another value keeps that value in its
// own parameter set, named and commented there (the Smith cell's Faraday
// constant, battery::kFaraday in battery/smith_cell.hpp).
#pragma once

namespace fchps {

// Faraday constant [C/mol] (CODATA 2018: 96485.33212).
inline constexpr double kFaradayConstant = 96485.0;
// Molar gas constant [J/(mol K)] (CODATA 2018: 8.314462618), to the four
// digits both reference models use (Pukrushpan et al. 2004; Smith and Wang
// 2006 with Dualfoil): their figures are reproduced with it.
inline constexpr double kGasConstant = 8.314;

}  // namespace fchps
