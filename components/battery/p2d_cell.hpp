// Pseudo-two-dimensional (Doyle-Fuller-Newman) lithium-ion cell, Di Domenico
// et al. 2010, eqs. (3)-(11), isothermal, as one two-pin electrical element.
//
// Sign conventions. As every two-pin element, p.i flows into p and out of n
// (p.i + n.i = 0); the discharge current is I = n.i = -p.i (I > 0
// discharges). x runs from the negative current collector (x = 0) through
// the separator to the positive collector (x = L). The kinetic unknown is the
// interfacial current density i_int = F j [A/m^2], j [mol m^-2 s^-1] the
// molar pore-wall flux, positive out of the solid (deintercalation); the
// paper's volumetric current is j^Li = a_s i_int. (A/m^2 rather than
// mol m^-2 s^-1 keeps the unknown O(1), which finite differences and the
// absolute tolerance need.)
//
// Discretisation: cell-centred finite volumes in x (N_n / N_s / N_p uniform
// cells per region) and, at every electrode cell, one spherical particle of
// N_r radial nodes (vertex-centred control volumes, the last on the
// surface) on a radial grid of radial_grid.hpp: by default the matched grid,
// whose 11 shells follow the exact surface response of the particle from
// ~0.03 s on (docs/battery-accuracy.md: within 0.5 mV of the converged
// cell up to 40C, where the uniform 11-node grid was 100 mV off). Every flux is computed once per face and added to the two
// cells it separates, with harmonic
// (series-resistance) face coefficients, so solid lithium, electrolyte
// lithium and charge are conserved to round-off. The collector current
// enters only as the Neumann flux of phi_s at x = 0 and x = L: no row
// couples the whole cell.
//
// Unknowns per electrode cell i: c_s at N_r radial nodes (differential), c_e
// (differential), phi_s, phi_e, i_int, theta_se (surface stoichiometry) and
// theta_bulk (particle mean stoichiometry), all algebraic except c_s, c_e;
// separator cells carry c_e and phi_e. Outputs: v = p.v - n.v, i (discharge
// current), soc (cathode bulk), soc_n (anode bulk).
//
// SOC = (theta_0% - mean theta_p) / (theta_0% - theta_100%) from the cathode:
// the Smith windows do not conserve lithium (docs/references/battery.md §1.2: 6.02 Ah cathode
// vs 7.19 Ah anode window), so the two electrodes' SOCs drift apart at
// I (1/Q_n - 1/Q_p); the cathode window is the cell's rated capacity and
// the electrode the Di Domenico EKF estimates. soc_n is the anode's, for
// models (SPMeT, fastDFN) that use it. Both start at soc0.
//
// The contact resistance R_f [Ohm m^2] is lumped at the positive terminal:
// v = phi_s(L) - phi_s(0) - R_f I / A. The whole model is at temperature T.
//
// Charge balances are pure Neumann problems whose rows sum to zero
// identically (telescoping fluxes, a_s i_int cancelling between phases, I/A
// in at x = 0 and out at x = L). One row is therefore redundant: the ionic
// balance of the last cell is dropped; phi_e's level is fixed by the
// kinetics, phi_s's by the terminals (phi_s(0) = n.v).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "fchps/components/battery/radial_grid.hpp"
#include "fchps/components/battery/smith_cell.hpp"
#include "fchps/components/electrical/pin.hpp"
#include "fchps/framework/solver.hpp"

namespace fchps::battery {

// Cells per region and radial nodes per particle. The default gives exactly
// 300 differential states, the order of Smith's finite-volume model quoted
// by the paper: (N_n + N_p) N_r + (N_n + N_s + N_p) = 24 * 11 + 36 = 300.
struct P2DMesh {
  int n_neg = 12, n_sep = 12, n_pos = 12, n_r = 11;
  // Radial node spacing (radial_grid.hpp); for Geometric the ratio of the
  // centre interval to the surface one, for Matched the start of the
  // matched window in R^2/D.
  RadialSpacing r_spacing = RadialSpacing::Matched;
  double r_stretch = 30.0;
  double r_t_min = 1e-5;
  int cells() const { return n_neg + n_sep + n_pos; }
  int differential_states() const { return (n_neg + n_pos) * n_r + cells(); }
};

// A positive value smooth in x with a floor: 0.5 (x + sqrt(x^2 + d^2)) = x
// for x >> d, d^2 / (4|x|) for x << -d. Keeps sqrt/pow/log of
// concentrations and their derivatives finite should an iterate leave the
// physical range (never reached in a run: the roots stop it first).
template <class T>
T smooth_positive(const T& x, double d) {
  return 0.5 * (x + sqrt(x * x + d * d));
}

class P2DCell : public Atomic<P2DCell> {
 public:
  P2DCell(std::string name, const CellParams& c = smith_cell(), P2DMesh mesh = {}, double soc_start = 1.0)
      : Atomic(std::move(name)),
        mesh_(check(mesh)),
        cell_(c),
        L_n(*this, "L_n", StoredIn{&cell_.neg.L}, "m", "negative electrode thickness", Bounds::positive()),
        L_s(*this, "L_s", StoredIn{&cell_.L_sep}, "m", "separator thickness", Bounds::positive()),
        L_p(*this, "L_p", StoredIn{&cell_.pos.L}, "m", "positive electrode thickness", Bounds::positive()),
        R_s_n(*this, "R_s_n", StoredIn{&cell_.neg.R_s}, "m", "negative particle radius", Bounds::positive()),
        R_s_p(*this, "R_s_p", StoredIn{&cell_.pos.R_s}, "m", "positive particle radius", Bounds::positive()),
        eps_s_n(*this, "eps_s_n", StoredIn{&cell_.neg.eps_s}, "1", "negative active volume fraction", Bounds::range(0, 1)),
        eps_s_p(*this, "eps_s_p", StoredIn{&cell_.pos.eps_s}, "1", "positive active volume fraction", Bounds::range(0, 1)),
        eps_e_n(*this, "eps_e_n", StoredIn{&cell_.neg.eps_e}, "1", "negative electrode porosity", Bounds::range(0, 1)),
        eps_e_s(*this, "eps_e_s", StoredIn{&cell_.eps_e_sep}, "1", "separator porosity", Bounds::range(0, 1)),
        eps_e_p(*this, "eps_e_p", StoredIn{&cell_.pos.eps_e}, "1", "positive electrode porosity", Bounds::range(0, 1)),
        sigma_n(*this, "sigma_n", StoredIn{&cell_.neg.sigma}, "S/m", "negative solid conductivity (eff. = eps_s sigma)", Bounds::positive()),
        sigma_p(*this, "sigma_p", StoredIn{&cell_.pos.sigma}, "S/m", "positive solid conductivity (eff. = eps_s sigma)", Bounds::positive()),
        D_s_n(*this, "D_s_n", StoredIn{&cell_.neg.D_s}, "m2/s", "negative solid diffusivity", Bounds::positive()),
        D_s_p(*this, "D_s_p", StoredIn{&cell_.pos.D_s}, "m2/s", "positive solid diffusivity", Bounds::positive()),
        c_max_n(*this, "c_max_n", StoredIn{&cell_.neg.c_s_max}, "mol/m3", "negative maximum solid concentration", Bounds::positive()),
        c_max_p(*this, "c_max_p", StoredIn{&cell_.pos.c_s_max}, "mol/m3", "positive maximum solid concentration", Bounds::positive()),
        k_n(*this, "k_n", StoredIn{&cell_.neg.k}, "A m-2 (mol m-3)^-1.5", "negative exchange-current rate constant", Bounds::positive()),
        k_p(*this, "k_p", StoredIn{&cell_.pos.k}, "A m-2 (mol m-3)^-1.5", "positive exchange-current rate constant", Bounds::positive()),
        theta0_n(*this, "theta0_n", StoredIn{&cell_.neg.theta_0}, "1", "negative stoichiometry at 0 % SOC", Bounds::range(0, 1)),
        theta100_n(*this, "theta100_n", StoredIn{&cell_.neg.theta_100}, "1", "negative stoichiometry at 100 % SOC", Bounds::range(0, 1)),
        theta0_p(*this, "theta0_p", StoredIn{&cell_.pos.theta_0}, "1", "positive stoichiometry at 0 % SOC", Bounds::range(0, 1)),
        theta100_p(*this, "theta100_p", StoredIn{&cell_.pos.theta_100}, "1", "positive stoichiometry at 100 % SOC", Bounds::range(0, 1)),
        t_plus(*this, "t_plus", StoredIn{&cell_.t_plus}, "1", "transference number", Bounds::range(0, 1)),
        D_e(*this, "D_e", StoredIn{&cell_.D_e}, "m2/s", "electrolyte diffusivity", Bounds::positive()),
        c_e0(*this, "c_e0", StoredIn{&cell_.c_e0}, "mol/m3", "initial electrolyte concentration", Bounds::positive()),
        alpha_a(*this, "alpha_a", StoredIn{&cell_.alpha_a}, "1", "anodic transfer coefficient", Bounds::positive()),
        alpha_c(*this, "alpha_c", StoredIn{&cell_.alpha_c}, "1", "cathodic transfer coefficient", Bounds::positive()),
        A(*this, "A", StoredIn{&cell_.area}, "m2", "electrode plate area", Bounds::positive()),
        R_f(*this, "R_f", StoredIn{&cell_.R_f}, "Ohm m2", "collector contact resistance (R_f / A in series)", Bounds::non_negative()),
        T(*this, "T", StoredIn{&cell_.T}, "K", "temperature (isothermal)", Bounds::positive()),
        brug(*this, "brug", StoredIn{&cell_.bruggeman}, "1", "Bruggeman exponent", Bounds::positive()),
        kappa_b(*this, "kappa_b", StoredIn{&cell_.kappa_exponent_coeff}, "1", "b in kappa = 1.58 c exp(b c^1.4), c in mol/L"),
        a_s_eps_e(*this, "a_s_eps_e", c.a_s_from_eps_e ? 1.0 : 0.0, "1",
                  "1: a_s = 3 eps_e / R_s (paper as printed), 0: 3 eps_s / R_s", Bounds::range(0, 1)),
        soc0(*this, "soc0", soc_start, "1", "initial SOC (both electrodes uniform in their windows)", Bounds::range(0, 1)),
        v_min(*this, "v_min", 2.8, "V", "discharge cut-off: the run stops below it", Bounds::positive()),
        v_max(*this, "v_max", 4.3, "V", "charge cut-off: the run stops above it", Bounds::positive()),
        theta_margin(*this, "theta_margin", 1e-4, "1",
                     "the run stops when a surface stoichiometry leaves (margin, 1 - margin)", Bounds::range(0, 0.5)),
        c_e_min(*this, "c_e_min", 1.0, "mol/m3", "the run stops when c_e falls below it", Bounds::non_negative()),
        v_accuracy(*this, "v_accuracy", 5e-3, "V",
                   "warn when the radial grid's estimated surface-potential error exceeds it (0: no check)",
                   Bounds::non_negative()) {
    declare_observables();
  }

  std::string type_name() const override { return "battery.P2DCell"; }
  const P2DMesh& mesh() const { return mesh_; }
  // The cell's parameters as set (by key or not), for the functions that
  // take a CellParams (open-circuit voltage, reduced models of this cell).
  CellParams cell_params() const {
    CellParams c = cell_;
    c.a_s_from_eps_e = a_s_eps_e() > 0.5;
    return c;
  }
  // The particles' radial grid for R = 1 (both electrodes share its shape).
  const RadialGrid& radial() const { return grid_; }

  electrical::Pin p{*this, "p"}, n{*this, "n"};

 private:
  P2DMesh mesh_;
  // The home of the 32 parameters that CellParams holds: each Parameter
  // stores its value here (StoredIn), so the equations, which read the
  // Parameters, and cell_params() see the same numbers.
  CellParams cell_;
  RadialGrid grid_ = radial_grid(mesh_.n_r, mesh_.r_spacing, mesh_.r_stretch, mesh_.r_t_min);
  // 1 / w_k: the shells' balances multiply by it (a division per shell and
  // face at every evaluation was the particles' largest cost).
  std::vector<double> inverse_weight_ = reciprocals(grid_.weight);
  static std::vector<double> reciprocals(std::vector<double> v) {
    for (double& x : v) x = 1.0 / x;
    return v;
  }
  static P2DMesh check(P2DMesh m) {
    if (m.n_neg < 1 || m.n_sep < 1 || m.n_pos < 1 || m.n_r < 2)
      throw ModelError("P2DCell: every region needs >= 1 cell and a particle >= 2 radial nodes");
    if (!(m.r_stretch >= 1.0)) throw ModelError("P2DCell: r_stretch must be >= 1");
    return m;
  }
  const int Nn = mesh_.n_neg, Ns = mesh_.n_sep, Np = mesh_.n_pos, Nr = mesh_.n_r, Nx = Nn + Ns + Np;

 public:
  // c_s_n[i * N_r + k]: radial node k (0 = centre, N_r - 1 = surface) of the particle of negative cell i (0 at x = 0).
  // Physical ranges, checked at outputs: the surface nodes and c_e have roots
  // that stop the run first; these catch the particles' inner nodes.
  VarArray c_s_n = variable_array("c_s_n", Nn * Nr, {.unit = "mol/m3", .nominal = 1e4, .min = 0.0});
  VarArray c_s_p = variable_array("c_s_p", Np * Nr, {.unit = "mol/m3", .nominal = 1e4, .min = 0.0});
  VarArray c_e = variable_array("c_e", Nx, {.unit = "mol/m3", .nominal = 1e3});  // all cells, x = 0 .. L
  VarArray phi_e = variable_array("phi_e", Nx, {.unit = "V"});
  VarArray phi_s_n = variable_array("phi_s_n", Nn, {.unit = "V"});
  VarArray phi_s_p = variable_array("phi_s_p", Np, {.unit = "V"});
  // Interfacial current density F j, positive out of the solid (anode on discharge).
  VarArray i_int_n = variable_array("i_int_n", Nn, {.unit = "A/m2", .nominal = 1.0});
  VarArray i_int_p = variable_array("i_int_p", Np, {.unit = "A/m2", .nominal = 1.0});
  VarArray theta_se_n = variable_array("theta_se_n", Nn, {.nominal = 0.5, .description = "surface stoichiometry c_se / c_s_max"});
  VarArray theta_se_p = variable_array("theta_se_p", Np, {.nominal = 0.5, .description = "surface stoichiometry c_se / c_s_max"});
  VarArray theta_n = variable_array("theta_n", Nn, {.nominal = 0.5, .min = 0.0, .max = 1.0, .description = "particle bulk stoichiometry"});
  VarArray theta_p = variable_array("theta_p", Np, {.nominal = 0.5, .min = 0.0, .max = 1.0, .description = "particle bulk stoichiometry"});
  Var v = variable("v", {.unit = "V", .description = "terminal voltage p.v - n.v"});
  Var i = variable("i", {.unit = "A", .description = "discharge current n.i = -p.i"});
  Var soc = variable("soc", {.description = "SOC from the cathode bulk stoichiometry"});
  Var soc_n = variable("soc_n", {.description = "SOC from the anode bulk stoichiometry"});

 private:
  // Every row but the ionic charge and Butler-Volmer rows is affine in the
  // unknowns with coefficients from parameters (diffusion stencils, means,
  // the terminals): declared so, those rows' Jacobian is evaluated once per
  // run, and the two families left, 7 and 5 unknowns a row, colour in one AD
  // sweep (the particles' means, 12 and 13 a row, took two).
  static constexpr EqOptions kAffine{.constant_jacobian = true};
  EqArray solid_n = equation_array("solid_diffusion_n", Nn * Nr, kAffine),
          solid_p = equation_array("solid_diffusion_p", Np * Nr, kAffine);
  EqArray electrolyte = equation_array("electrolyte_diffusion", Nx, kAffine);
  EqArray ionic = equation_array("ionic_charge", Nx - 1);
  EqArray electronic_n = equation_array("electronic_charge_n", Nn, kAffine),
          electronic_p = equation_array("electronic_charge_p", Np, kAffine);
  EqArray kinetics_n = equation_array("butler_volmer_n", Nn), kinetics_p = equation_array("butler_volmer_p", Np);
  EqArray surface_n = equation_array("surface_n", Nn, kAffine), surface_p = equation_array("surface_p", Np, kAffine);
  EqArray bulk_n = equation_array("bulk_n", Nn, kAffine), bulk_p = equation_array("bulk_p", Np, kAffine);
  Eq current_balance = equation("current_balance", kAffine), terminal_n = equation("terminal_n", kAffine),
     terminal_p = equation("terminal_p", kAffine), voltage = equation("voltage", kAffine),
     current = equation("current", kAffine), soc_p_def = equation("soc_cathode", kAffine),
     soc_n_def = equation("soc_anode", kAffine);

 public:
  Parameter L_n, L_s, L_p, R_s_n, R_s_p, eps_s_n, eps_s_p, eps_e_n, eps_e_s, eps_e_p, sigma_n, sigma_p, D_s_n, D_s_p,
      c_max_n, c_max_p, k_n, k_p, theta0_n, theta100_n, theta0_p, theta100_p, t_plus, D_e, c_e0, alpha_a, alpha_c,
      A, R_f, T, brug, kappa_b, a_s_eps_e, soc0, v_min, v_max, theta_margin, c_e_min, v_accuracy;

  // Specific interfacial areas [1/m] (correction 1 unless a_s_eps_e = 1).
  double a_s_n() const { return 3.0 * (a_s_eps_e() > 0.5 ? eps_e_n() : eps_s_n()) / R_s_n(); }
  double a_s_p() const { return 3.0 * (a_s_eps_e() > 0.5 ? eps_e_p() : eps_s_p()) / R_s_p(); }
  // Cathode window capacity [Ah], the reference of soc.
  double capacity_cathode_Ah() const {
    return eps_s_p() * L_p() * A() * kFaraday * c_max_p() * (theta0_p() - theta100_p()) / 3600.0;
  }
  double capacity_anode_Ah() const {
    return eps_s_n() * L_n() * A() * kFaraday * c_max_n() * (theta100_n() - theta0_n()) / 3600.0;
  }
  // Stoichiometries at the start (uniform state at soc0).
  double theta_n_start() const { return theta0_n() + soc0() * (theta100_n() - theta0_n()); }
  double theta_p_start() const { return theta0_p() + soc0() * (theta100_p() - theta0_p()); }

  template <class S> void equations(Local<S>& e) const {
    const double F = kFaraday, f = F / (kGas * T());
    const S I = e(n.i);  // discharge current, A
    const double Ia_coeff = 1.0 / A();  // I / A: collector current density

    // An AD sweep for the rows that are not affine (ionic charge and
    // Butler-Volmer) skips the affine ones: their Jacobian is kept.
    const bool affine_rows = e.constant_rows_wanted();

    // ---- eq. (8): solid diffusion in every particle; eqs. (9)-(11) kinetics
    if (affine_rows) {
      particles(e, c_s_n, i_int_n, theta_se_n, theta_n, solid_n, surface_n, bulk_n, Nn, R_s_n(), D_s_n(), c_max_n());
      particles(e, c_s_p, i_int_p, theta_se_p, theta_p, solid_p, surface_p, bulk_p, Np, R_s_p(), D_s_p(), c_max_p());
    }
    kinetics<S, true>(e, f, phi_s_n, i_int_n, theta_se_n, kinetics_n, 0, Nn, k_n(), c_max_n());
    kinetics<S, false>(e, f, phi_s_p, i_int_p, theta_se_p, kinetics_p, Nn + Ns, Np, k_p(), c_max_p());

    // ---- eqs. (4), (6): electronic charge, i_s = -sigma_eff dphi_s/dx,
    // d i_s/dx = -a_s i_int; i_s = I/A at both collectors, 0 at the separator.
    if (affine_rows) {
      electronic(e, phi_s_n, i_int_n, electronic_n, Nn, L_n() / Nn, eps_s_n() * sigma_n(), a_s_n());
      electronic(e, phi_s_p, i_int_p, electronic_p, Np, L_p() / Np, eps_s_p() * sigma_p(), a_s_p());
      e[electronic_n[0]] -= Ia_coeff * I;       // I/A enters at x = 0
      e[electronic_p[Np - 1]] += Ia_coeff * I;  // and leaves at x = L
    }

    // ---- eqs. (3), (5), (7): electrolyte mass and charge over all cells.
    // Row of cell i: (flux out - flux in) - source = 0, each face flux once.
    const double diff_pot = 2.0 * kGas * T() / F * (1.0 - t_plus());  // -kappa_D / kappa_eff
    const double dl = 1e-6 * c_e0();                                  // floor of c_e in kappa, log
    S kap_prev{}, lnc_prev{};
    double rd_prev = 0.0, dx_prev = 0.0;
    // eps_e^brug of the three regions (Bruggeman), once per residual, not per cell.
    const double eps_brug[3] = {pow(eps_e_n(), brug()), pow(eps_e_s(), brug()), pow(eps_e_p(), brug())};
    for (int k = 0; k < Nx; ++k) {
      const Cell c = cell(k);
      const S ce = smooth_positive(e(c_e[k]), dl);
      const S lnc = log(ce);
      const S kap = eps_brug[c.region] * kappa_from_log(ce, lnc, kappa_b());  // kappa_eff
      const double rd = c.dx / (2.0 * eps_brug[c.region] * D_e());  // half-cell diffusion resistance
      S source_mol{}, source_charge{};
      if (c.region == 0) {
        source_charge = c.a_s * c.dx * e(i_int_n[c.local]);  // A/m^2
        source_mol = (1.0 - t_plus()) / F * source_charge;     // mol m^-2 s^-1
      } else if (c.region == 2) {
        source_charge = c.a_s * c.dx * e(i_int_p[c.local]);
        source_mol = (1.0 - t_plus()) / F * source_charge;
      }
      e[electrolyte[k]] = c.eps_e * c.dx * e.der(c_e[k]) - source_mol;
      if (k < Nx - 1) e[ionic[k]] = -source_charge;
      if (k > 0) {  // face between k-1 and k
        const S N_face = -(e(c_e[k]) - e(c_e[k - 1])) / (rd_prev + rd);  // mol m^-2 s^-1, +x
        e[electrolyte[k - 1]] += N_face;
        e[electrolyte[k]] -= N_face;
        const S R_face = dx_prev / (2.0 * kap_prev) + c.dx / (2.0 * kap);  // Ohm m^2, harmonic mean
        const S i_face = -((e(phi_e[k]) - e(phi_e[k - 1])) - diff_pot * (lnc - lnc_prev)) / R_face;  // A/m^2
        e[ionic[k - 1]] += i_face;
        if (k < Nx - 1) e[ionic[k]] -= i_face;
      }
      kap_prev = kap;
      lnc_prev = lnc;
      rd_prev = rd;
      dx_prev = c.dx;
    }

    // ---- terminals: phi_s extrapolated to the collectors; R_f lumped at p.
    if (!affine_rows) return;
    const double dxn = L_n() / Nn, dxp = L_p() / Np;
    e[current_balance] = e(p.i) + e(n.i);
    e[terminal_n] = e(n.v) - (e(phi_s_n[0]) + Ia_coeff * I * dxn / (2.0 * eps_s_n() * sigma_n()));
    e[terminal_p] = e(p.v) - (e(phi_s_p[Np - 1]) - Ia_coeff * I * dxp / (2.0 * eps_s_p() * sigma_p()) -
                              R_f() * Ia_coeff * I);
    e[voltage] = e(v) - (e(p.v) - e(n.v));
    e[current] = e(i) - I;
    S mean_p{}, mean_n{};
    for (int k = 0; k < Np; ++k) mean_p += e(theta_p[k]);
    for (int k = 0; k < Nn; ++k) mean_n += e(theta_n[k]);
    e[soc_p_def] = e(soc) - (theta0_p() - mean_p / double(Np)) / (theta0_p() - theta100_p());
    e[soc_n_def] = e(soc_n) - (mean_n / double(Nn) - theta0_n()) / (theta100_n() - theta0_n());
  }

  // Uniform state at soc0; potentials from the OCPs (phi_s = n.v in the
  // anode, phi_e = n.v - U_n, phi_s = n.v + U_p - U_n in the cathode) and
  // j = 0: the initial Newton then only has to add the small overpotentials,
  // whatever the applied current (the exchange capacity a_s L i0 ~ 3e3 A/m^2
  // dwarfs 6 A/m^2 at 1C).
  void start(double* x, double*) const override {
    const double tn = theta_n_start(), tp = theta_p_start();
    const double un = U_n(tn), up = U_p(tp), v0 = x[n.v.index];
    for (int k = 0; k < c_s_n.size(); ++k) x[c_s_n[k].index] = tn * c_max_n();
    for (int k = 0; k < c_s_p.size(); ++k) x[c_s_p[k].index] = tp * c_max_p();
    for (int k = 0; k < Nx; ++k) {
      x[c_e[k].index] = c_e0();
      x[phi_e[k].index] = v0 - un;
    }
    for (int k = 0; k < Nn; ++k) {
      x[phi_s_n[k].index] = v0;
      x[theta_se_n[k].index] = x[theta_n[k].index] = tn;
    }
    for (int k = 0; k < Np; ++k) {
      x[phi_s_p[k].index] = v0 + up - un;
      x[theta_se_p[k].index] = x[theta_p[k].index] = tp;
    }
    if (x[p.v.index] == v0) x[p.v.index] = v0 + up - un;
    x[v.index] = up - un;
    x[soc.index] = x[soc_n.index] = soc0();
  }

  // Roots: 0 v - v_min, 1 v_max - v, then the worst margin of each bound
  // over the cells: 2 / 3 the anode's surface stoichiometry above
  // theta_margin / below 1 - theta_margin, 4 / 5 the cathode's, 6 c_e above
  // c_e_min. The smallest of continuous functions is continuous, so its
  // first zero is the first cell's crossing, located as exactly as one root
  // per cell would locate it; IDA's root check costs per function at every
  // step, so 7 functions instead of 2 + 2 (N_neg + N_pos) + N_x.
  enum Root { kVMin, kVMax, kAnodeLow, kAnodeHigh, kCathodeLow, kCathodeHigh, kElectrolyteLow, kRoots };
  int root_count() const override { return kRoots; }
  void roots(const Local<double>& e, double* g) const override {
    g[kVMin] = e(v) - v_min();
    g[kVMax] = v_max() - e(v);
    const auto lowest = [&](VarArray a) {
      double m = e(a[0]);
      for (int k = 1; k < a.size(); ++k) m = std::min(m, e(a[k]));
      return m;
    };
    const auto highest = [&](VarArray a) {
      double m = e(a[0]);
      for (int k = 1; k < a.size(); ++k) m = std::max(m, e(a[k]));
      return m;
    };
    g[kAnodeLow] = lowest(theta_se_n) - theta_margin();
    g[kAnodeHigh] = 1.0 - theta_margin() - highest(theta_se_n);
    g[kCathodeLow] = lowest(theta_se_p) - theta_margin();
    g[kCathodeHigh] = 1.0 - theta_margin() - highest(theta_se_p);
    g[kElectrolyteLow] = lowest(c_e) - c_e_min();
  }
  // dF/dy' is eps_e dx on the electrolyte rows and 1 on the shells' rows.
  bool constant_mass() const override { return true; }
  // The radial grid's accuracy at an output (AtomicComponent::check_output).
  // In each particle the shells hold a surface-to-bulk difference Delta
  // under the flux j; read as a point of a constant-flux transient, the
  // grid's own step response (RadialGrid::surface_error) gives the error of
  // the surface stoichiometry it carries there, in units of j R / (D c_max).
  // Times the local OCP slope |dU/dtheta| at the surface that is a
  // surface-potential error; the slope is capped at 4x the electrode's mean
  // slope over its window (0.18 V anode, 0.84 V cathode for the Smith cell),
  // so that the dive of U_p that ends a discharge, which magnifies any
  // grid's error in V at a given time but not in the time to the cut-off,
  // does not count. The first output where one particle's estimate exceeds
  // v_accuracy is reported, once. This covers the radial grid only, not the
  // x mesh or the time step.
  bool checks_outputs() const override { return v_accuracy() > 0; }
  void check_output(const Local<double>& e, OutputWarnings& w) const override {
    if (!w.wants("radial_grid")) return;
    struct Worst {
      double volts = 0, delta = 0, theta_error = 0;
      int cell = -1;
      bool anode = true;
    } worst;
    auto scan = [&](VarArray j, VarArray th_se, VarArray th, int cells, double R, double D, double c_max, auto U,
                    double th0, double th100, bool anode) {
      const double cap = 4.0 * std::abs(U(th0) - U(th100)) / std::abs(th0 - th100);
      for (int q = 0; q < cells; ++q) {
        const double scale = std::abs(e(j[q])) / kFaraday * R / (D * c_max);  // theta per unit j R / D
        if (!(scale > 0)) continue;
        const double delta = std::abs(e(th[q]) - e(th_se[q]));
        const double theta_error = scale * grid_.surface_error(delta / scale);
        // The slope is at most the cap: a particle that cannot exceed v_accuracy
        // (nor so be the one reported) needs no U; most particles are so.
        if (!(cap * theta_error > v_accuracy())) continue;
        const double x = std::clamp(e(th_se[q]), 1e-3, 1.0 - 1e-3), h = 1e-6;
        const double slope = std::min(cap, std::abs(U(x + h) - U(x - h)) / (2 * h));
        if (slope * theta_error > worst.volts) worst = {slope * theta_error, delta, theta_error, q, anode};
      }
    };
    scan(i_int_n, theta_se_n, theta_n, Nn, R_s_n(), D_s_n(), c_max_n(), [](double x) { return U_n(x); },
         theta0_n(), theta100_n(), true);
    scan(i_int_p, theta_se_p, theta_p, Np, R_s_p(), D_s_p(), c_max_p(), [](double x) { return U_p(x); },
         theta0_p(), theta100_p(), false);
    if (!(worst.volts > v_accuracy())) return;
    std::ostringstream msg;
    msg << "battery cell '" << path() << "': the radial grid (" << Nr << " nodes, " << spacing_name(mesh_.r_spacing)
        << ") does not resolve the particle surface: estimated surface-potential error " << worst.volts * 1e3
        << " mV > v_accuracy = " << v_accuracy() * 1e3 << " mV in the " << (worst.anode ? "anode" : "cathode")
        << " particle of x cell " << (worst.anode ? worst.cell : Nn + Ns + worst.cell) << " of " << Nx
        << " at t = " << e.t << " s (surface - bulk stoichiometry "
        << worst.delta << ", estimated error " << worst.theta_error
        << "); refine n_r or use the matched radial grid (docs/battery-accuracy.md)";
    w.warn("radial_grid", msg.str());
  }

  void on_event(EventContext& ctx) const override {
    std::ostringstream msg;
    msg << "battery cell '" << path() << "': ";
    // The cell whose value set the root function: the lowest or the highest.
    const auto worst = [&](VarArray a, bool low) {
      int q = 0;
      for (int k = 1; k < a.size(); ++k)
        if (low ? ctx(a[k]) < ctx(a[q]) : ctx(a[k]) > ctx(a[q])) q = k;
      return q;
    };
    const auto surface = [&](const char* electrode, const char* name, VarArray th, bool low, int first_cell) {
      const int k = worst(th, low);
      msg << electrode << " surface stoichiometry " << name << "[" << k << "] = " << ctx(th[k])
          << " (x cell " << first_cell + k << ") left (" << theta_margin() << ", " << 1 - theta_margin() << ") ("
          << (low ? "depletion" : "saturation") << ")";
    };
    // A cut-off crossed against the current (v rising to v_max on a
    // discharge, falling to v_min on a charge) is no cut-off: the cell
    // cannot do that, the model has left its range (a surface nearly
    // emptied or filled, where the voltage runs away in microseconds).
    const bool against = ctx.which == kVMax ? ctx(i) > 0 : ctx.which == kVMin && ctx(i) < 0;
    const auto closest_surface = [&] {
      const int qn = worst(theta_se_n, true), Qn = worst(theta_se_n, false);
      const int qp = worst(theta_se_p, true), Qp = worst(theta_se_p, false);
      const double margins[4] = {ctx(theta_se_n[qn]), 1 - ctx(theta_se_n[Qn]), ctx(theta_se_p[qp]),
                                 1 - ctx(theta_se_p[Qp])};
      const int m = static_cast<int>(std::min_element(margins, margins + 4) - margins);
      const char* names[4] = {"theta_se_n", "theta_se_n", "theta_se_p", "theta_se_p"};
      const int cells[4] = {qn, Qn, qp, Qp};
      msg << "; the surface stoichiometry closest to its bounds is " << names[m] << "[" << cells[m]
          << "] = " << ctx((m < 2 ? theta_se_n : theta_se_p)[cells[m]])
          << " (a larger cell.theta_margin stops the run there)";
    };
    switch (ctx.which) {
      case kVMin:
      case kVMax:
        if (against) {
          msg << "terminal voltage " << (ctx.which == kVMax ? "rose to v_max = " : "fell to v_min = ")
              << (ctx.which == kVMax ? v_max() : v_min()) << " V while " << (ctx(i) > 0 ? "discharging" : "charging")
              << ": the model has left its range";
          closest_surface();
        } else if (ctx.which == kVMin) {
          msg << "terminal voltage reached the cut-off v_min = " << v_min() << " V";
        } else {
          msg << "terminal voltage reached the charge cut-off v_max = " << v_max() << " V";
        }
        break;
      case kAnodeLow: surface("anode", "theta_se_n", theta_se_n, true, 0); break;
      case kAnodeHigh: surface("anode", "theta_se_n", theta_se_n, false, 0); break;
      case kCathodeLow: surface("cathode", "theta_se_p", theta_se_p, true, Nn + Ns); break;
      case kCathodeHigh: surface("cathode", "theta_se_p", theta_se_p, false, Nn + Ns); break;
      default: {
        const int k = worst(c_e, true);
        msg << "electrolyte concentration c_e[" << k << "] = " << ctx(c_e[k]) << " mol/m3 fell below c_e_min = "
            << c_e_min() << " mol/m3";
      }
    }
    msg << " at t = " << ctx.t << " s (v = " << ctx(v) << " V, i = " << ctx(i) << " A, soc = " << ctx(soc) << ")";
    // Reaching a voltage cut-off is how a discharge ends; leaving the
    // physical range of a concentration is an error.
    if (ctx.which <= kVMax && !against) ctx.stop(msg.str());
    else throw SolverError(msg.str(), ctx.t);
  }

 private:
  void declare_observables();
  struct Cell {
    int region, local;  // 0 negative, 1 separator, 2 positive; index within the region
    double dx, eps_e, a_s;
  };
  Cell cell(int k) const {
    if (k < Nn) return {0, k, L_n() / Nn, eps_e_n(), a_s_n()};
    if (k < Nn + Ns) return {1, k - Nn, L_s() / Ns, eps_e_s(), 0.0};
    return {2, k - Nn - Ns, L_p() / Np, eps_e_p(), a_s_p()};
  }

  // Eq. (8) in conservative form on the radial grid (radial_grid.hpp):
  // vertex-centred shells, node 0 at the centre, node N_r - 1 on the
  // surface; R^3/3 w_k dc_k/dt = D R [g_{k+1} (c_{k+1} - c_k) - g_k (c_k - c_{k-1})]
  // - [surface] R^2 j, j = i_int / F. The surface node is c_se itself, so a
  // current step does not move c_se at t = 0+ (a cell-centred outer shell
  // extrapolated with j dr / 2D would, by ~10 mV at 1C).
  // theta_bulk = sum w_k c_k / c_max.
  template <class S>
  void particles(Local<S>& e, VarArray cs, VarArray j, VarArray th_se, VarArray th_bulk, EqArray rows, EqArray surf,
                 EqArray bulk, int cells, double R, double D, double c_max) const {
    const double* w = grid_.weight.data();
    const double* inverse_w = inverse_weight_.data();
    const double* g = grid_.conductance.data();
    const double k_diff = 3.0 * D / (R * R), k_flux = 3.0 / (R * kFaraday * w[Nr - 1]), inverse_c_max = 1.0 / c_max;
    for (int q = 0; q < cells; ++q) {
      const int o = q * Nr;
      S mass{};
      for (int k = 0; k < Nr; ++k) {
        e[rows[o + k]] = e.der(cs[o + k]);
        if (k > 0) {  // face between nodes k-1 and k: outward flux (per k_diff)
          const S Q = g[k] * (e(cs[o + k]) - e(cs[o + k - 1]));
          e[rows[o + k - 1]] -= k_diff * inverse_w[k - 1] * Q;
          e[rows[o + k]] += k_diff * inverse_w[k] * Q;
        }
        mass += w[k] * e(cs[o + k]);
      }
      e[rows[o + Nr - 1]] += k_flux * e(j[q]);
      e[surf[q]] = e(th_se[q]) - e(cs[o + Nr - 1]) * inverse_c_max;
      e[bulk[q]] = e(th_bulk[q]) - mass * inverse_c_max;
    }
  }

  // Eqs. (9)-(11): i_int = F j = i0 [exp(alpha_a f eta) - exp(-alpha_c f eta)],
  // eta = phi_s - phi_e - U(theta_se), i0 = k c_e^aa (c_max - c_se)^aa c_se^ac
  // (correction 3). Concentrations pass a smooth floor (1e-6 c_max, 1e-6 c_e0).
  template <class S, bool negative>
  void kinetics(Local<S>& e, double f, VarArray phis, VarArray j, VarArray th_se, EqArray rows, int x0, int cells,
                double k_rate, double c_max) const {
    const double d_th = 1e-6, d_ce = 1e-6 * c_e0();
    for (int q = 0; q < cells; ++q) {
      // theta and the vacancy fraction 1 - theta pass a smooth floor, so
      // U_n's 1/x and the square roots stay finite at any iterate (exact in
      // the physical range up to 1e-12 / theta).
      const S th = smooth_positive(e(th_se[q]), d_th);
      const S vac = smooth_positive(1.0 - e(th_se[q]), d_th);
      const S ce = smooth_positive(e(c_e[x0 + q]), d_ce);
      S U{};
      if constexpr (negative) U = U_n(th); else U = U_p(th);
      const S eta = e(phis[q]) - e(phi_e[x0 + q]) - U;
      // One power of the product where alpha_a = alpha_c (a square root for
      // the usual 0.5): the powers dominate the cost of this residual.
      S i0;
      if (alpha_a() == alpha_c()) {
        const S product = ce * (vac * c_max) * (th * c_max);
        i0 = k_rate * (alpha_a() == 0.5 ? sqrt(product) : pow(product, alpha_a()));
      } else {
        i0 = k_rate * pow(ce * (vac * c_max), alpha_a()) * pow(th * c_max, alpha_c());
      }
      // Where alpha_a = alpha_c the bracket is e^z - 1/e^z: one exponential
      // (limited_exp's linear continuation only beyond |z| = 40).
      S rate;
      if (const S z = alpha_a() * f * eta; alpha_a() == alpha_c() && std::abs(value_of(z)) < 40.0) {
        const S ez = exp(z);
        rate = ez - 1.0 / ez;
      } else {
        rate = limited_exp(alpha_a() * f * eta) - limited_exp(-alpha_c() * f * eta);
      }
      e[rows[q]] = e(j[q]) - i0 * rate;
    }
  }

  // Eqs. (4), (6) in one electrode: row q = i_s,out - i_s,in + a_s i_int dx,
  // interior faces only (the collector flux is added by the caller).
  template <class S>
  void electronic(Local<S>& e, VarArray phis, VarArray j, EqArray rows, int cells, double dx, double sigma_eff,
                  double a_s) const {
    for (int q = 0; q < cells; ++q) e[rows[q]] = a_s * dx * e(j[q]);
    for (int q = 1; q < cells; ++q) {
      const S i_face = -sigma_eff * (e(phis[q]) - e(phis[q - 1])) / dx;
      e[rows[q - 1]] += i_face;
      e[rows[q]] -= i_face;
    }
  }
};

// Named outputs computed from the state at each output (observables, not
// DAE rows: a row summing all nodes would be dense in the Jacobian):
//   P                        terminal power v i [W] (discharge positive)
//   theta_se_n_min/max       surface stoichiometry extremes, negative electrode
//   theta_se_p_min/max       the same, positive electrode
//   c_e_min/max              electrolyte concentration extremes [mol/m3]
//   n_Li_solid               lithium in both electrodes' particles [mol]
//                            = A sum_i eps_s,i dx_i c_max theta_bulk,i
//   n_Li_electrolyte         lithium ions in the electrolyte [mol] = A sum_k eps_e,k dx_k c_e,k
//   soc_solid_min/max        the cathode's fullest / emptiest solid node as a local SOC
// Both inventories are constant to round-off in a conservative scheme, which the tests check.
inline void P2DCell::declare_observables() {
  auto extreme = [this](VarArray a, bool want_max) {
    return [a, want_max](const Reading& r) {
      double e = want_max ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      for (int k = 0; k < a.size(); ++k) e = want_max ? std::max(e, r(a[k])) : std::min(e, r(a[k]));
      return e;
    };
  };
  observable("P", "W", "terminal power v i (discharge positive)", [this](const Reading& r) { return r(v) * r(i); });
  observable("theta_se_n_min", "1", "lowest anode surface stoichiometry", extreme(theta_se_n, false));
  observable("theta_se_n_max", "1", "highest anode surface stoichiometry", extreme(theta_se_n, true));
  observable("theta_se_p_min", "1", "lowest cathode surface stoichiometry", extreme(theta_se_p, false));
  observable("theta_se_p_max", "1", "highest cathode surface stoichiometry", extreme(theta_se_p, true));
  observable("c_e_min", "mol/m3", "lowest electrolyte concentration", extreme(c_e, false));
  observable("c_e_max", "mol/m3", "highest electrolyte concentration", extreme(c_e, true));
  observable("n_Li_solid", "mol", "lithium in both electrodes' particles", [this](const Reading& r) {
    const double w_n = A() * eps_s_n() * L_n() / Nn * c_max_n(), w_p = A() * eps_s_p() * L_p() / Np * c_max_p();
    double n = 0;
    for (int k = 0; k < Nn; ++k) n += w_n * r(theta_n[k]);
    for (int k = 0; k < Np; ++k) n += w_p * r(theta_p[k]);
    return n;
  });
  observable("n_Li_electrolyte", "mol", "lithium ions in the electrolyte", [this](const Reading& r) {
    double n = 0;
    for (int k = 0; k < Nx; ++k) {
      const double w = k < Nn ? A() * eps_e_n() * L_n() / Nn
                              : k < Nn + Ns ? A() * eps_e_s() * L_s() / Ns : A() * eps_e_p() * L_p() / Np;
      n += w * r(c_e[k]);
    }
    return n;
  });
  auto local_soc = [this](double c) { return (theta0_p() - c / c_max_p()) / (theta0_p() - theta100_p()); };
  observable("soc_solid_min", "1", "the cathode's fullest solid node as a local SOC", [=, this](const Reading& r) {
    return local_soc(extreme(c_s_p, true)(r));
  });
  observable("soc_solid_max", "1", "the cathode's emptiest solid node as a local SOC", [=, this](const Reading& r) {
    return local_soc(extreme(c_s_p, false)(r));
  });
}

}  // namespace fchps::battery
