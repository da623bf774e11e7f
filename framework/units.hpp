// Units in names. Every user-facing key of a dimensional value carries its
// unit (`R_Ohm`, `D_s_n_m2_per_s`, `t_end_s`), so a file or a command line
// says what it means and a value in the wrong unit is caught by its name.
// The tag is derived from the declared unit by one rule, so component
// authors declare a unit once and the key follows.
#pragma once

#include <string>

namespace fchps {

// The unit written as a key suffix: "1" (dimensionless) -> "", "Ohm" ->
// "Ohm", "m2/s" -> "m2_per_s", "J/(kg.K)" -> "J_per_kg_K", "1/s" ->
// "per_s", "A m2.5/mol1.5" -> "A_m2p5_per_mol1p5". Factors are separated by
// spaces or '.', one '/' starts the denominator, parentheses are dropped
// and a decimal point inside an exponent becomes 'p'.
std::string unit_tag(const std::string& unit);

// name + "_" + unit_tag(unit), or the name alone for dimensionless values.
std::string unit_key(const std::string& name, const std::string& unit);

}  // namespace fchps
