// Single-particle model (SPM) of the Smith cell, sharing CellParams with the
// P2D cell, in the form of Di Domenico/Speltino's 4th-order EKF model
// (docs/references/battery.md §2.2): one averaged cathode particle discretised in r, the anode
// tied to it by lithium conservation.
//
// States (nx = Nr, default 4 = the paper's filter order): the cathode
// stoichiometry theta_p = c_s,p / c_smax_p at the Nr radial nodes of the
// vertex-centred scheme of P2DCell (node 0 at the centre, node Nr-1 on the
// surface, node k owns the shell between mid-points). With Nr = 11 the
// particle is exactly P2DCell's default radial discretisation.
//   d(V_k theta_k)/dt = (face fluxes) - [k = Nr-1] R^2 j_p / c_smax_p,
//   j_p = -I / (F a_s_p L_p A)   [mol m^-2 s^-1, positive out of the solid]
// u[0] = I, the discharge current [A] (I > 0 discharges, as P2DCell's i).
// y[0] = terminal voltage [V]:
//   V = U_p(theta_se,p) + eta_p - U_n(theta_se,n) - eta_n - (R_f + R_ohm) I / A
//   eta = (2 R T / F) asinh(i_int / (2 i0))  (Butler-Volmer, alpha_a = alpha_c = 0.5)
//   i0 = k sqrt(c_e0 (c_max - c_se) c_se), i_int,n = I/(a_s_n L_n A), i_int,p = -I/(a_s_p L_p A)
// Anode (no state, as the paper: its average mode is unobservable from V):
//   bulk by lithium conservation from an anchor state where both electrodes
//   sit in their windows at soc_anchor (use the P2D run's soc0):
//     eps_n L_n c_smax_n (theta_n - theta_n,a) = -eps_p L_p c_smax_p (theta_p,bulk - theta_p,a),
//     with eps = a_s R_s / 3 (the solid volume fraction the SPM's own
//     particle balance implies, so that conservation holds exactly for any
//     perturbed a_s);
//   surface by the quasi-steady parabolic profile (Subramanian's polynomial
//   approximation): theta_se,n = theta_n - j_n R_s_n / (5 D_s_n c_smax_n),
//   j_n = I / (F a_s_n L_n A). This is where D_s_n (Table 2) enters.
// R_ohm [Ohm m^2] lumps the x-averaged electrolyte and solid ohmic drops of
// the SPMe (Marquis et al. 2019) at c_e0:
//   L_n/(3 kappa_n) + L_s/kappa_s + L_p/(3 kappa_p) + L_n/(3 sigma_n) + L_p/(3 sigma_p),
//   all effective (Bruggeman, eps_s sigma); about 0.33 mOhm for the Smith cell
//   (2 mV at 1C) against R_f / A = 1.91 mOhm. Electrolyte concentration
//   polarisation is not modelled (it is what the SPMe would add).
// SOC (cathode-based, as P2DCell's soc): (theta0_p - theta_p,bulk) / (theta0_p - theta100_p).
//
// Every parameter of the paper's Table 2 robustness study is a named member
// (c_smax_p, c_smax_n, D_s_n, a_s_p, a_s_n, A): perturb a copy of the model,
// or carry derivative lanes in them (P = Dual<M>, with_parameters) to
// differentiate a filter built on the model.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "fchps/components/battery/p2d_cell.hpp"
#include "fchps/components/battery/smith_cell.hpp"
#include "fchps/components/electrical/pin.hpp"

namespace fchps::battery {

// The SPM's parameters outside Table 2 (always double).
struct SpmFixedParameters {
  double D_s_p = 0, R_s_p = 0, R_s_n = 0, L_p = 0, L_n = 0;  // m^2/s, m
  double k_p = 0, k_n = 0, c_e0 = 0, temperature = 298.15;  // ..., mol/m^3, K
  double R_f = 0, R_ohm = 0;  // Ohm m^2
  double theta0_p = 0, theta100_p = 0, theta0_n = 0, theta100_n = 0;
  double theta_n_anchor = 0, theta_p_anchor = 0;  // lithium-conservation anchor
};

// Table 2's parameters in the paper's order (the names of SingleParticleModel's members).
inline constexpr int kTable2Count = 6;
inline constexpr const char* kTable2Names[kTable2Count] = {"c_smax_p", "c_smax_n", "D_s_n", "a_s_p", "a_s_n", "A"};

// P is the type of the Table 2 parameters: double, or Dual<M> to
// differentiate the filter with respect to them (with_parameters below).
template <int Nr = 4, class P = double>
struct SingleParticleModel : SpmFixedParameters {
  static_assert(Nr >= 2, "SingleParticleModel needs at least two radial nodes (centre and surface)");
  static constexpr int nx = Nr, nu = 1, ny = 1;
  static constexpr bool affine_in_x = true;  // linear diffusion driven by the current (ExtendedKalmanFilter)

  // ---- the paper's Table 2 parameters
  P c_smax_p = 0.0, c_smax_n = 0.0;  // mol/m^3
  P D_s_n = 0.0;                     // m^2/s
  P a_s_p = 0.0, a_s_n = 0.0;        // 1/m
  P A = 0.0;                         // m^2

  // Table 2's parameters by index, in kTable2Names' order.
  P& table2(int k) { return *table2_members(*this)[k]; }
  const P& table2(int k) const { return *table2_members(*this)[k]; }
  // The same model with Table 2's parameters as Q (e.g. Dual<6>, to be seeded).
  template <class Q> SingleParticleModel<Nr, Q> with_parameters() const {
    SingleParticleModel<Nr, Q> m;
    static_cast<SpmFixedParameters&>(m) = *this;
    for (int k = 0; k < kTable2Count; ++k) m.table2(k) = Q(table2(k));
    return m;
  }

  static SingleParticleModel from(const CellParams& c, double soc_anchor = 1.0) {
    SingleParticleModel m;
    m.c_smax_p = c.pos.c_s_max;
    m.c_smax_n = c.neg.c_s_max;
    m.D_s_n = c.neg.D_s;
    m.a_s_p = specific_area(c.pos, c.a_s_from_eps_e);
    m.a_s_n = specific_area(c.neg, c.a_s_from_eps_e);
    m.A = c.area;
    m.D_s_p = c.pos.D_s;
    m.R_s_p = c.pos.R_s;
    m.R_s_n = c.neg.R_s;
    m.L_p = c.pos.L;
    m.L_n = c.neg.L;
    m.k_p = c.pos.k;
    m.k_n = c.neg.k;
    m.c_e0 = c.c_e0;
    m.temperature = c.T;
    m.R_f = c.R_f;
    const double kap = kappa(c.c_e0, c.kappa_exponent_coeff);
    auto keff = [&](double eps) { return std::pow(eps, c.bruggeman) * kap; };
    m.R_ohm = c.neg.L / (3 * keff(c.neg.eps_e)) + c.L_sep / keff(c.eps_e_sep) + c.pos.L / (3 * keff(c.pos.eps_e)) +
              c.neg.L / (3 * c.neg.eps_s * c.neg.sigma) + c.pos.L / (3 * c.pos.eps_s * c.pos.sigma);
    m.theta0_p = c.pos.theta_0;
    m.theta100_p = c.pos.theta_100;
    m.theta0_n = c.neg.theta_0;
    m.theta100_n = c.neg.theta_100;
    m.anchor(soc_anchor);
    return m;
  }

  // Places the lithium-conservation anchor: both electrodes in their windows at soc.
  void anchor(double soc) {
    theta_p_anchor = theta0_p + soc * (theta100_p - theta0_p);
    theta_n_anchor = theta0_n + soc * (theta100_n - theta0_n);
  }
  // Uniform cathode particle at a cathode SOC.
  std::array<double, nx> uniform_state(double soc) const {
    std::array<double, nx> x{};
    x.fill(theta0_p + soc * (theta100_p - theta0_p));
    return x;
  }

  // Radial control volumes (4 pi dropped), as P2DCell::node_volume, divided by R^3/3.
  static double weight(int k) {
    const double dr = 1.0 / (Nr - 1);
    const double r0 = k == 0 ? 0.0 : (k - 0.5) * dr, r1 = k == Nr - 1 ? 1.0 : (k + 0.5) * dr;
    return r1 * r1 * r1 - r0 * r0 * r0;  // sums to 1
  }

  template <class T> T theta_p_bulk(const T* x) const {
    T s{};
    for (int k = 0; k < Nr; ++k) s += weight(k) * x[k];
    return s;
  }
  template <class T> T soc(const T* x) const { return (theta0_p - theta_p_bulk(x)) / (theta0_p - theta100_p); }
  template <class T> T theta_n_bulk(const T* x) const {
    const P eps_p = a_s_p * R_s_p / 3.0, eps_n = a_s_n * R_s_n / 3.0;
    const P ratio = (eps_p * L_p * c_smax_p) / (eps_n * L_n * c_smax_n);
    return theta_n_anchor - ratio * (theta_p_bulk(x) - theta_p_anchor);
  }

  // dtheta/dt of the cathode nodes at discharge current I (any scalars).
  template <class T, class U> void rhs(const T* x, const U& I, T* dxdt) const {
    const double R = R_s_p, dr = R / (Nr - 1);
    const auto j_p = -I / (kFaraday * a_s_p * L_p * A);  // U or P, whichever carries more
    for (int k = 0; k < Nr; ++k) dxdt[k] = T(0.0);
    for (int k = 1; k < Nr; ++k) {
      const double rf = (k - 0.5) * dr;
      const T Q = -D_s_p * rf * rf * (x[k] - x[k - 1]) / dr;  // outward, theta m^3/s per 4 pi
      dxdt[k - 1] -= Q / volume(k - 1);
      dxdt[k] += Q / volume(k);
    }
    dxdt[Nr - 1] -= R * R * j_p / (c_smax_p * volume(Nr - 1));
  }

  // Terminal voltage at discharge current I (anode surface quasi-steady).
  template <class T, class U> T voltage(const T* x, const U& I) const {
    const auto j_n = I / (kFaraday * a_s_n * L_n * A);
    return voltage_at(x, I, T(theta_n_bulk(x) - j_n * R_s_n / (5.0 * D_s_n * c_smax_n)));
  }
  // Terminal voltage with the anode surface stoichiometry xn given.
  template <class T, class U> T voltage_at(const T* x, const U& I, const T& xn) const {
    return voltage_at(x, I, xn, T(c_e0), T(c_e0));
  }
  // The same with the electrolyte concentrations the exchange currents see
  // in the anode and the cathode (the SPMe's electrode means, spme.hpp).
  template <class T, class U> T voltage_at(const T* x, const U& I, const T& xn, const T& ce_n, const T& ce_p) const {
    const double f = kFaraday / (kGas * temperature);
    const T th_p = smooth_positive(T(x[Nr - 1]), 1e-6);
    const T vac_p = smooth_positive(1.0 - x[Nr - 1], 1e-6);
    const T th_n = smooth_positive(xn, 1e-6), vac_n = smooth_positive(1.0 - xn, 1e-6);
    const T i0_p = k_p * sqrt(ce_p * (vac_p * c_smax_p) * (th_p * c_smax_p));
    const T i0_n = k_n * sqrt(ce_n * (vac_n * c_smax_n) * (th_n * c_smax_n));
    const auto i_p = -I / (a_s_p * L_p * A), i_n = I / (a_s_n * L_n * A);
    const T eta_p = 2.0 / f * asinh(i_p / (2.0 * i0_p)), eta_n = 2.0 / f * asinh(i_n / (2.0 * i0_n));
    return U_p(th_p) + eta_p - U_n(th_n) - eta_n - (R_f + R_ohm) / A * I;
  }

  // ExtendedKalmanFilter interface.
  template <class T> void f(const T* x, const double* u, T* dxdt) const { rhs(x, u[0], dxdt); }
  template <class T> void h(const T* x, const double* u, T* y) const { y[0] = voltage(x, u[0]); }

  // Cathode window capacity [Ah] the model's dynamics imply (eps = a_s R / 3).
  P capacity_Ah() const {
    return (a_s_p * R_s_p / 3.0) * L_p * A * kFaraday * c_smax_p * (theta0_p - theta100_p) / 3600.0;
  }

 private:
  double volume(int k) const { return weight(k) * R_s_p * R_s_p * R_s_p / 3.0; }
  template <class Self> static auto table2_members(Self& m) {
    return std::array{&m.c_smax_p, &m.c_smax_n, &m.D_s_n, &m.a_s_p, &m.a_s_n, &m.A};
  }
};

// The SPM with the anode surface lag, for the EKF: nx = Nr + 1. The
// quasi-steady parabolic anode profile of SingleParticleModel jumps to its
// full surface depletion -j R / (5 D) as soon as the current changes; the
// real one (the P2D's) builds up over ~R^2 / (30 D) = 170 s for the Smith
// anode. The extra state is the volume-averaged concentration flux of the
// three-parameter polynomial profile (Subramanian, Diwakar, Tapriyal,
// J. Electrochem. Soc. 152 (2005) A2002), scaled by c_max [1/m]:
//   dz/dt = -30 D/R^2 z - 45/(2 R^2) j/c_max,
//   theta_se,n = theta_n,bulk + (8 R/35) z - R j/(35 D c_max),
// which tends to the parabolic profile at steady state and starts at 0 from
// rest. Without it the filter's voltage is biased by several mV for minutes
// after each current change at 1C, and its SOC by about 1 %.
template <int Nr = 4, class P = double>
struct SpmWithAnodeLag {
  static constexpr int nx = Nr + 1, nu = 1, ny = 1;
  static constexpr bool affine_in_x = true;  // linear diffusion and lag, driven by the current (ExtendedKalmanFilter)
  SingleParticleModel<Nr, P> spm;

  template <class Q> SpmWithAnodeLag<Nr, Q> with_parameters() const { return {spm.template with_parameters<Q>()}; }
  template <class U> auto anode_flux(const U& I) const {  // j_n / c_max [m/s]
    return I / (kFaraday * spm.a_s_n * spm.L_n * spm.A) / spm.c_smax_n;
  }
  template <class T> void f(const T* x, const double* u, T* dxdt) const {
    spm.rhs(x, u[0], dxdt);
    const double R = spm.R_s_n;
    const P D = spm.D_s_n;
    dxdt[Nr] = -30.0 * D / (R * R) * x[Nr] - 45.0 / (2.0 * R * R) * anode_flux(u[0]);
  }
  template <class T> void h(const T* x, const double* u, T* y) const {
    y[0] = spm.voltage_at(x, u[0], anode_surface(x, u[0]));
  }
  // Anode surface stoichiometry from the bulk (lithium conservation) and the lag state.
  template <class T> T anode_surface(const T* x, double I) const {
    const double R = spm.R_s_n;
    const P D = spm.D_s_n;
    return spm.theta_n_bulk(x) + (8.0 * R / 35.0) * x[Nr] - R / (35.0 * D) * anode_flux(I);
  }
  std::array<double, nx> uniform_state(double soc) const {  // at rest: no flux term
    std::array<double, nx> x{};
    const auto cathode = spm.uniform_state(soc);
    for (int k = 0; k < Nr; ++k) x[k] = cathode[k];
    return x;
  }
};

// The SPM as a two-pin electrical component (same sign conventions as
// P2DCell: p.i + n.i = 0, discharge current I = n.i). Unknowns: theta_p[Nr]
// (differential), v, i, soc. Parameters are those of the model struct.
template <int Nr = 4>
class SpmCell : public Atomic<SpmCell<Nr>> {
  using Base = Atomic<SpmCell<Nr>>;

 public:
  using Model = SingleParticleModel<Nr>;
  SpmCell(std::string name, const CellParams& c = smith_cell(), double soc_start = 1.0)
      : Base(std::move(name)),
        model(Model::from(c, soc_start)),
        soc0(*this, "soc0", soc_start, "1", "initial SOC (uniform particle; lithium anchor)", Bounds::range(0, 1)),
        v_min(*this, "v_min", 2.8, "V", "discharge cut-off", Bounds::positive()),
        v_max(*this, "v_max", 4.3, "V", "charge cut-off", Bounds::positive()) {}
  std::string type_name() const override { return "battery.SpmCell"; }
  bool constant_mass() const override { return true; }  // 1 on the shells' rows

  electrical::Pin p{*this, "p"}, n{*this, "n"};
  VarArray theta_p = this->variable_array("theta_p", Nr, {.nominal = 0.5, .description = "cathode stoichiometry at the radial nodes"});
  Var v = this->variable("v", {.unit = "V", .description = "terminal voltage p.v - n.v"});
  Var i = this->variable("i", {.unit = "A", .description = "discharge current n.i"});
  Var soc = this->variable("soc", {.description = "SOC from the cathode bulk stoichiometry"});
  Model model;  // set before an Assembly is built (the anchor follows soc0 in start())

  template <class S> void equations(Local<S>& e) const {
    Model m = model;
    m.anchor(soc0());
    S x[Nr], dx[Nr];
    for (int k = 0; k < Nr; ++k) x[k] = e(theta_p[k]);
    const S I = e(n.i);
    m.rhs(x, I, dx);
    for (int k = 0; k < Nr; ++k) e[diffusion[k]] = e.der(theta_p[k]) - dx[k];
    e[current_balance] = e(p.i) + e(n.i);
    e[terminal] = e(p.v) - e(n.v) - m.voltage(x, I);
    e[voltage_def] = e(v) - (e(p.v) - e(n.v));
    e[current_def] = e(i) - I;
    e[soc_def] = e(soc) - m.soc(x);
  }
  void start(double* x, double*) const override {
    Model m = model;
    m.anchor(soc0());
    const auto x0 = m.uniform_state(soc0());
    for (int k = 0; k < Nr; ++k) x[theta_p[k].index] = x0[k];
    x[soc.index] = soc0();
  }
  int root_count() const override { return 2; }
  void roots(const Local<double>& e, double* g) const override {
    g[0] = e(v) - v_min();
    g[1] = v_max() - e(v);
  }
  void on_event(EventContext& ctx) const override {
    ctx.stop("SPM cell '" + this->path() + "': terminal voltage reached the " +
             (ctx.which == 0 ? std::string("cut-off v_min") : std::string("charge cut-off v_max")) + " at t = " +
             std::to_string(ctx.t) + " s");
  }

 private:
  EqArray diffusion = this->equation_array("solid_diffusion_p", Nr);
  Eq current_balance = this->equation("current_balance"), terminal = this->equation("terminal"),
     voltage_def = this->equation("voltage"), current_def = this->equation("current"), soc_def = this->equation("soc");

 public:
  Parameter soc0, v_min, v_max;
};

}  // namespace fchps::battery
