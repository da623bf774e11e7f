// Named outputs of a P2D cell computed from its state at each output time
// (post-processing columns for the Recorder, not DAE rows: a row summing all
// nodes would be dense in the Jacobian):
//   <cell>.P                     terminal power v i [W] (discharge positive)
//   <cell>.theta_se_n_min/max    surface stoichiometry extremes, negative electrode
//   <cell>.theta_se_p_min/max    the same, positive electrode
//   <cell>.c_e_min/max           electrolyte concentration extremes [mol/m3]
//   <cell>.n_Li_solid            lithium in both electrodes' particles [mol]
//                                = A sum_i eps_s,i dx_i c_max theta_bulk,i
//   <cell>.n_Li_electrolyte      lithium ions in the electrolyte [mol]
//                                = A sum_k eps_e,k dx_k c_e,k
// Both inventories are constant to round-off in a conservative scheme
// (docs/references/battery.md §5.1), which the tests check.
#pragma once

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "components/battery/p2d_cell.hpp"
#include "framework/recorder.hpp"

namespace fchps::battery {

inline std::vector<Recorder::Derived> p2d_observables(const Assembly& a, const std::string& path) {
  const P2DCell* cell = nullptr;
  for (const auto& L : a.leaves())
    if (L.component->path() == path) cell = dynamic_cast<const P2DCell*>(L.component);
  if (!cell) throw ModelError("no P2D cell '" + path + "' in the model");
  const P2DMesh& m = cell->mesh();
  auto index = [&](const std::string& name) {
    const int k = a.find(path + "." + name);
    if (k < 0) throw ModelError("P2D cell '" + path + "' has no variable '" + name + "'");
    return k;
  };
  auto indices = [&](const std::string& array, int count) {
    std::vector<int> out;
    for (int k = 0; k < count; ++k) out.push_back(index(array + "[" + std::to_string(k) + "]"));
    return out;
  };
  const int v = index("v"), i = index("i");
  const auto se_n = indices("theta_se_n", m.n_neg), se_p = indices("theta_se_p", m.n_pos);
  const auto bulk_n = indices("theta_n", m.n_neg), bulk_p = indices("theta_p", m.n_pos);
  const auto c_e = indices("c_e", m.cells());
  // Weights per node [m^3 / (mol/m^3) -> mol per unit value], from the parameters at set-up.
  const double area = cell->A();
  const double w_n = area * cell->eps_s_n() * cell->L_n() / m.n_neg * cell->c_max_n();
  const double w_p = area * cell->eps_s_p() * cell->L_p() / m.n_pos * cell->c_max_p();
  std::vector<double> w_e;
  for (int k = 0; k < m.cells(); ++k) {
    if (k < m.n_neg) w_e.push_back(area * cell->eps_e_n() * cell->L_n() / m.n_neg);
    else if (k < m.n_neg + m.n_sep) w_e.push_back(area * cell->eps_e_s() * cell->L_s() / m.n_sep);
    else w_e.push_back(area * cell->eps_e_p() * cell->L_p() / m.n_pos);
  }
  auto extreme = [](std::vector<int> idx, bool want_max) {
    return [idx, want_max](const double* y) {
      double e = want_max ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      for (int j : idx) e = want_max ? std::max(e, y[j]) : std::min(e, y[j]);
      return e;
    };
  };
  const std::string p = path + ".";
  return {
      {p + "P", "W", [v, i](const double* y) { return y[v] * y[i]; }},
      {p + "theta_se_n_min", "1", extreme(se_n, false)},
      {p + "theta_se_n_max", "1", extreme(se_n, true)},
      {p + "theta_se_p_min", "1", extreme(se_p, false)},
      {p + "theta_se_p_max", "1", extreme(se_p, true)},
      {p + "c_e_min", "mol/m3", extreme(c_e, false)},
      {p + "c_e_max", "mol/m3", extreme(c_e, true)},
      {p + "n_Li_solid", "mol",
       [bulk_n, bulk_p, w_n, w_p](const double* y) {
         double n = 0;
         for (int j : bulk_n) n += w_n * y[j];
         for (int j : bulk_p) n += w_p * y[j];
         return n;
       }},
      {p + "n_Li_electrolyte", "mol",
       [c_e, w_e](const double* y) {
         double n = 0;
         for (std::size_t k = 0; k < c_e.size(); ++k) n += w_e[k] * y[c_e[k]];
         return n;
       }},
  };
}

}  // namespace fchps::battery
