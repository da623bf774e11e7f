// The parameter set's named choices (pukrushpan2004.hpp) as settings:
// "p_sat" and "eta_cp", by name, B1 by default.
#pragma once

#include <string>
#include <vector>

#include "fchps/components/fuelcell/pukrushpan2004.hpp"
#include "fchps/framework/settings.hpp"

namespace fchps::fuelcell {

template <class E> std::vector<std::string> choice_names() {
  const auto& names = pukrushpan2004::ChoiceNames<E>::names;
  return std::vector<std::string>(names.begin(), names.end());
}

inline const Fields<pukrushpan2004::Choices>& choice_fields() {
  static const Fields<pukrushpan2004::Choices> fields = [] {
    namespace b1 = pukrushpan2004;
    Fields<b1::Choices> f;
    f.choice("p_sat", &b1::Choices::p_sat, choice_names<b1::SaturationPressure>(),
             "water saturation-pressure correlation (nguyen-white: B1)")
        .choice("eta_cp", &b1::Choices::eta_cp, choice_names<b1::CompressorEfficiency>(),
                "compressor efficiency (max-0.8: B1)");
    return f;
  }();
  return fields;
}

}  // namespace fchps::fuelcell
