// The abstraction-cost baseline of issue 8 (benchmark 6): the P2D cell of
// components/battery/p2d_cell.hpp written once more by hand as one flat
// residual F(t, y, y') and one hand-written analytic sparse Jacobian
// dF/dy + cj dF/dy' in CSC, driven by IDA + KLU directly. No framework:
// only the parameter values (smith_cell.hpp), the radial grid
// (radial_grid.hpp) and the closed-form OCP,
// conductivity and limited exponential are shared, so that both sides
// compute the same numbers.
//
// Same mesh, same finite volumes, same unknowns and rows as P2DCell, with the
// circuit of `fchps run cell-discharge` folded in as a hand-writer would:
// the discharge current I is a constant and the negative terminal is the
// ground (n.v = 0), so the cell's port unknowns p.v, p.i, n.v, n.i, the
// source's and the ground's disappear, and the cell's rows terminal_p and
// voltage become one row v = phi_s(L) - ... (the assembled model has 443
// unknowns, this one 436; everything else is row for row the same).
//
// A baseline only, not part of the library.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fchps/components/battery/radial_grid.hpp"
#include "fchps/components/battery/smith_cell.hpp"

namespace fchps::flat {

struct Mesh {
  int n_neg = 12, n_sep = 12, n_pos = 12, n_r = 11;  // P2DMesh's default: 300 differential states
  // P2DMesh's default radial grid (flat_p2d_check fails if the two differ).
  battery::RadialSpacing r_spacing = battery::RadialSpacing::Matched;
  double r_stretch = 30.0;
  double r_t_min = 1e-5;
};

class FlatP2D {
 public:
  FlatP2D(const battery::CellParams& c, Mesh mesh, double soc0, double current_A);

  int size() const { return n_; }
  // Unknown layout, in P2DCell's declaration order.
  int cs_n(int cell, int node) const { return o_csn_ + cell * Nr + node; }
  int cs_p(int cell, int node) const { return o_csp_ + cell * Nr + node; }
  int ce(int k) const { return o_ce_ + k; }
  int phie(int k) const { return o_phie_ + k; }
  int phis_n(int q) const { return o_phisn_ + q; }
  int phis_p(int q) const { return o_phisp_ + q; }
  int j_n(int q) const { return o_jn_ + q; }
  int j_p(int q) const { return o_jp_ + q; }
  int th_se_n(int q) const { return o_thsen_ + q; }
  int th_se_p(int q) const { return o_thsep_ + q; }
  int th_n(int q) const { return o_thn_ + q; }
  int th_p(int q) const { return o_thp_ + q; }
  int v() const { return o_v_; }

  // The framework's name of unknown j and of row r ("cell.c_s_n[3]",
  // "cell.butler_volmer_p[0]"): only for the comparison with the assembly.
  // The row "cell.voltage" here is the assembly's terminal_p + voltage.
  std::string unknown_name(int j) const;
  std::string row_name(int r) const;

  const std::vector<double>& nominal() const { return nominal_; }         // atol = atol * nominal
  const std::vector<char>& differential() const { return differential_; }  // IDASetId

  // Uniform state at soc0, potentials from the OCPs, i_int = 0 (as P2DCell::start).
  void start(double* y, double* yp) const;
  // Hot path, no allocation.
  void residual(const double* y, const double* yp, double* r) const;
  // values[k] of the CSC pattern below: dF/dy + cj dF/dy'.
  void jacobian(const double* y, double cj, double* values) const;
  const std::vector<int64_t>& colptr() const { return colptr_; }
  const std::vector<int64_t>& rowind() const { return rowind_; }
  int64_t nnz() const { return static_cast<int64_t>(rowind_.size()); }

  // P2DCell's roots: v - v_min, v_max - v, surface stoichiometry margins, c_e floor.
  int root_count() const { return 7; }
  void roots(const double* y, double* g) const;

 private:
  template <class Sink> void jacobian_entries(const double* y, double cj, Sink& add) const;

  const int Nn, Ns, Np, Nr, Nx;
  int n_ = 0;
  int o_csn_, o_csp_, o_ce_, o_phie_, o_phisn_, o_phisp_, o_jn_, o_jp_, o_thsen_, o_thsep_, o_thn_, o_thp_, o_v_;
  // Rows, in P2DCell's declaration order.
  int r_solid_n_, r_solid_p_, r_elyte_, r_ionic_, r_eln_, r_elp_, r_bvn_, r_bvp_, r_surfn_, r_surfp_, r_bulkn_,
      r_bulkp_, r_term_n_, r_voltage_, r_current_, r_soc_, r_soc_n_;

  // Parameters and the constants a hand-writer computes once.
  battery::CellParams c_;
  double I_, soc0_, f_, a_s_n_, a_s_p_, dxn_, dxs_, dxp_, diff_pot_, dl_;
  double v_min_ = 2.8, v_max_ = 4.3, theta_margin_ = 1e-4, c_e_min_ = 1.0;
  struct Particle {  // per electrode: radial finite volumes
    double R, D, c_max, v_total;
    std::vector<double> inv_vol, vol, g;  // g[k] = D R conductance[k], face between k-1 and k
  } pn_, pp_;
  struct XCell {  // per x cell
    int region, local;
    double dx, eps_e, a_s, eps_brug, rd;  // rd: half-cell electrolyte diffusion resistance
  };
  std::vector<XCell> x_;

  std::vector<double> nominal_;
  std::vector<char> differential_;
  std::vector<int64_t> colptr_, rowind_;
  std::vector<int64_t> slot_;  // CSC slot of the k-th add of jacobian_entries
  // Per-x-cell scratch of the residual and Jacobian (sized once).
  mutable std::vector<double> kap_, dkap_, lnc_, dlnc_;
};

struct FlatRunOptions {
  double rtol = 1e-6, atol = 1e-8;  // the cell-discharge scenario's
  double t_end = 4500.0, output_interval = 30.0;
  bool all_roots = true;  // false: only the cut-off root v - v_min
  int klu_ordering = 0;   // AMD, as the framework's default
  // Start values (size() each), e.g. the framework's consistent start mapped
  // by name; nullptr: start() (uniform state), and IDACalcIC alone makes it consistent.
  const double* y0 = nullptr;
  const double* yp0 = nullptr;
};
struct FlatRunResult {
  double t_stop = 0.0, v_end = 0.0;
  long steps = 0, residual_evals = 0, jacobian_evals = 0, root_evals = 0, nonlinear_iterations = 0;
  bool cut_off = false;  // stopped at v = v_min
};
// Consistent start by IDACalcIC, then IDA + KLU to the cut-off (or t_end).
// Throws std::runtime_error on a solver failure.
FlatRunResult run_flat_discharge(const FlatP2D& model, const FlatRunOptions& options);

}  // namespace fchps::flat
