// Helpers shared by the battery tests: solver options, probing cell
// variables by name in a simulation state, and lithium inventories computed
// from the unknowns (the post-processing that keeps dense sums out of the DAE).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "fchps/components/battery/p2d_cell.hpp"
#include "fchps/framework/assembly.hpp"
#include "fchps/framework/solver.hpp"
#include "fchps/framework/solver_settings.hpp"

namespace fchps::battery_testing {

using battery::P2DCell;

// solver_options with the tight defaults of the cell tests.
inline SolverOptions options(double t_end, double interval, double rtol = 1e-8, double atol = 1e-10) {
  return solver_options(t_end, interval, rtol, atol);
}

inline const P2DCell& cell_of(const Component& model) {
  return dynamic_cast<const P2DCell&>(*static_cast<const Composite&>(model).child("cell"));
}

// Reads a cell variable from a simulation state by name.
struct Probe {
  const Assembly& a;
  const std::vector<double>& y;
  double operator()(const std::string& name) const {
    const int k = a.find("cell." + name);
    if (k < 0) throw std::runtime_error("no variable cell." + name);
    return y[k];
  }
  double operator()(const std::string& array, int k) const { return (*this)(array + "[" + std::to_string(k) + "]"); }
};

// Lithium inventories [mol], computed here from the unknowns: each
// particle's mean is sum_k w_k c_k with the shell weights of the cell's
// radial grid (radial_grid.hpp; battery_test.cpp checks them against the
// shell volumes).
struct Inventory {
  double solid_n = 0, solid_p = 0, electrolyte = 0;
  double total() const { return solid_n + solid_p + electrolyte; }
};
inline Inventory lithium(const P2DCell& c, const Probe& y) {
  const auto& m = c.mesh();
  const int nr = m.n_r;
  const auto& w = c.radial().weight;
  auto particle = [&](const std::string& name, int cell) {
    double s = 0;
    for (int k = 0; k < nr; ++k) s += w[k] * y(name, cell * nr + k);
    return s;  // particle mean concentration
  };
  Inventory inv;
  for (int i = 0; i < m.n_neg; ++i)
    inv.solid_n += c.A() * c.eps_s_n() * c.L_n() / m.n_neg * particle("c_s_n", i);
  for (int i = 0; i < m.n_pos; ++i)
    inv.solid_p += c.A() * c.eps_s_p() * c.L_p() / m.n_pos * particle("c_s_p", i);
  for (int i = 0; i < m.cells(); ++i) {
    const bool neg = i < m.n_neg, sep = !neg && i < m.n_neg + m.n_sep;
    const double dx = neg ? c.L_n() / m.n_neg : sep ? c.L_s() / m.n_sep : c.L_p() / m.n_pos;
    const double eps = neg ? c.eps_e_n() : sep ? c.eps_e_s() : c.eps_e_p();
    inv.electrolyte += c.A() * eps * dx * y("c_e", i);
  }
  return inv;
}

}  // namespace fchps::battery_testing
