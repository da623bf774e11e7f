// Checks the flat P2D baseline (flat_p2d.hpp) against the component-assembled
// cell of `fchps run cell-discharge`: residual and Jacobian at one state,
// unknowns and rows matched by name. Run by ctest (flat_p2d_check) so that
// the baseline of the abstraction-cost benchmark stays the same model; a
// correctness check, never a timing.
//
// The state: the assembled discharge half-way (t = 1800 s, real gradients
// everywhere), then every cell unknown and derivative perturbed (seeded), so
// that no row is zero by consistency. The circuit unknowns stay consistent
// (n.v = 0, n.i = 6 A), which is what the flat model assumes; p.v enters only
// terminal_p and voltage, whose sum is the flat row "cell.voltage".
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <string>
#include <vector>

#include "fchps/app/run.hpp"
#include "bench/flat_p2d.hpp"
#include "fchps/framework/solver.hpp"
#include "fchps/systems/battery_systems.hpp"

using namespace fchps;

int main() {
  auto model = build_cell_discharge(1.0, 1.0);
  Assembly a(*model);
  SolverOptions o = prepare_run({"cell-discharge", {}, {}, ""}).build.options;
  Simulation sim(a, o);
  sim.advance_to(1800.0);
  std::vector<double> ya = sim.y(), ypa = sim.yp();

  const flat::FlatP2D f(battery::smith_cell(), flat::Mesh{}, 1.0, 6.0);
  const int n = f.size(), na = a.size();
  std::vector<int> col(n), row(n), row2(n, -1);  // flat -> assembled
  const auto& eq = a.equation_names();
  auto find_row = [&](const std::string& name) {
    for (int i = 0; i < static_cast<int>(eq.size()); ++i)
      if (eq[i] == name) return i;
    std::fprintf(stderr, "no assembled row '%s'\n", name.c_str());
    std::exit(2);
  };
  for (int j = 0; j < n; ++j) {
    col[j] = a.find(f.unknown_name(j));
    if (col[j] < 0) {
      std::fprintf(stderr, "no assembled unknown '%s'\n", f.unknown_name(j).c_str());
      return 2;
    }
    row[j] = find_row(f.row_name(j));
    if (f.row_name(j) == "cell.voltage") row2[j] = find_row("cell.terminal_p");
  }

  // Seeded perturbation of the cell's unknowns (relative and absolute in units of the nominal).
  uint64_t seed = 12345;
  auto uniform = [&] {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0;
  };
  for (int j = 0; j < n; ++j) {
    const double nom = f.nominal()[j];
    ya[col[j]] = ya[col[j]] * (1.0 + 1e-3 * uniform()) + 1e-4 * nom * uniform();
    if (f.differential()[j]) ypa[col[j]] += 1e-4 * nom * uniform();
  }
  std::vector<double> y(n), yp(n);
  for (int j = 0; j < n; ++j) y[j] = ya[col[j]], yp[j] = ypa[col[j]];

  // Residuals: relative to the row's own size, floored at 1e-12 of the largest row of the same block.
  std::vector<double> ra(na), r(n);
  a.residual(sim.time(), ya.data(), ypa.data(), ra.data());
  f.residual(y.data(), yp.data(), r.data());
  double worst_r = 0.0;
  int worst_r_row = 0;
  std::vector<double> ref(n);
  double ref_max = 0.0;
  for (int i = 0; i < n; ++i) {
    ref[i] = ra[row[i]] + (row2[i] >= 0 ? ra[row2[i]] : 0.0);
    ref_max = std::max(ref_max, std::abs(ref[i]));
  }
  for (int i = 0; i < n; ++i) {
    const double e = std::abs(r[i] - ref[i]) / std::max(std::abs(ref[i]), 1e-12 * ref_max);
    if (e > worst_r) worst_r = e, worst_r_row = i;
  }

  // Jacobians with cj = 25: every flat entry against the assembled one, and
  // every assembled entry between matched rows and columns must be in the flat pattern.
  const double cj = 25.0;
  const SparsityPattern& P = a.pattern();
  std::vector<double> ones(na, 1.0), cjs(na, cj), va(P.nnz()), vf(f.nnz());
  a.jacobian(sim.time(), ya.data(), ypa.data(), ones.data(), cjs.data(), va.data());
  f.jacobian(y.data(), cj, vf.data());
  auto asm_entry = [&](int i, int j) {
    const int64_t s1 = P.slot(row[i], col[j]);
    double v = s1 >= 0 ? va[s1] : 0.0;
    if (row2[i] >= 0) {
      const int64_t s2 = P.slot(row2[i], col[j]);
      v += s2 >= 0 ? va[s2] : 0.0;
    }
    return v;
  };
  double worst_j = 0.0, col_max = 0.0;
  int worst_i = 0, worst_c = 0;
  long missing = 0;
  std::vector<int> flat_row_of(na, -1);
  for (int i = 0; i < n; ++i) flat_row_of[row[i]] = i;
  for (int j = 0; j < n; ++j) {
    col_max = 0.0;
    for (int64_t k = f.colptr()[j]; k < f.colptr()[j + 1]; ++k) col_max = std::max(col_max, std::abs(vf[k]));
    for (int64_t k = f.colptr()[j]; k < f.colptr()[j + 1]; ++k) {
      const int i = static_cast<int>(f.rowind()[k]);
      const double ref_v = asm_entry(i, j);
      const double e = std::abs(vf[k] - ref_v) / std::max(std::abs(ref_v), 1e-14 * col_max);
      if (e > worst_j) worst_j = e, worst_i = i, worst_c = j;
    }
    // Assembled entries of this column in matched rows that the flat pattern lacks.
    for (int64_t k = P.colptr[col[j]]; k < P.colptr[col[j] + 1]; ++k) {
      const int i = flat_row_of[P.rowind[k]];
      if (i < 0 || va[k] == 0.0) continue;
      bool found = false;
      for (int64_t q = f.colptr()[j]; q < f.colptr()[j + 1] && !found; ++q) found = f.rowind()[q] == i;
      if (!found) {
        ++missing;
        std::fprintf(stderr, "flat pattern lacks (%s, %s) = %g\n", f.row_name(i).c_str(), f.unknown_name(j).c_str(),
                     va[k]);
      }
    }
  }
  std::printf("flat P2D: %d unknowns, %lld Jacobian entries (assembled: %d unknowns, %lld)\n", n,
              static_cast<long long>(f.nnz()), na, static_cast<long long>(P.nnz()));
  std::printf("residual: worst relative difference %.3g at '%s'\n", worst_r, f.row_name(worst_r_row).c_str());
  std::printf("jacobian: worst relative difference %.3g at ('%s', '%s'); %ld assembled entries missing\n", worst_j,
              f.row_name(worst_i).c_str(), f.unknown_name(worst_c).c_str(), missing);
  const bool ok = worst_r < 1e-10 && worst_j < 1e-9 && missing == 0;
  std::printf("%s\n", ok ? "OK" : "MISMATCH");
  return ok ? 0 : 1;
}
