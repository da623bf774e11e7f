// Hand-written flat P2D residual, analytic Jacobian and IDA + KLU driver
// (see flat_p2d.hpp). Every formula mirrors P2DCell::equations line by line;
// the comments name the P2DCell block each one copies.
#include "bench/flat_p2d.hpp"

#include "fchps/framework/serial_vector_ops.hpp"

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace fchps::flat {
namespace {

using battery::kFaraday;
using battery::kGas;

// P2DCell's smooth floor 0.5 (x + sqrt(x^2 + d^2)) and its derivative.
inline double sp(double x, double d) { return 0.5 * (x + std::sqrt(x * x + d * d)); }
inline double dsp(double x, double d) { return 0.5 * (1.0 + x / std::sqrt(x * x + d * d)); }

// d/dz of battery::limited_exp.
inline double dlimited_exp(double z) { return z < 40.0 ? std::exp(z) : 2.3538526683701998541e17; }

// dU/dtheta of battery::U_n and battery::U_p (smith_cell.hpp), by hand.
inline double dU_n(double x) {
  return 5.0647 - 0.5 * 12.578 / std::sqrt(x) + 8.6322e-4 / (x * x) + 1.5 * 2.1765e-5 * std::sqrt(x) +
         15.0 * 0.46016 * std::exp(15.0 * (0.06 - x)) + 2.4326 * 0.55364 * std::exp(-2.4326 * (x - 0.92));
}
inline double dU_p(double y) {
  const double y2 = y * y, y3 = y2 * y, y4 = y2 * y2, y5 = y4 * y;
  return 6.0 * 85.681 * y5 - 5.0 * 357.70 * y4 + 4.0 * 613.89 * y3 - 3.0 * 555.65 * y2 + 2.0 * 281.06 * y - 76.648 -
         0.30987 * dlimited_exp(5.657 * std::pow(y, 115.0)) * 5.657 * 115.0 * std::pow(y, 114.0);
}
// d kappa / d c_e of battery::kappa (c in mol/L inside).
inline double dkappa(double c_e, double b) {
  const double c = c_e * 1e-3, c14 = std::pow(c, 1.4);
  return 1e-3 * 1.58 * std::exp(b * c14) * (1.0 + 1.4 * b * c14);
}

// The two modes of jacobian_entries: record the pattern, or add values.
struct PatternSink {
  std::vector<std::pair<int64_t, int64_t>> entries;  // (col, row) in call order
  void operator()(int row, int col, double) { entries.emplace_back(col, row); }
};
struct FillSink {
  double* values;
  const int64_t* slot;
  int64_t k = 0;
  void operator()(int, int, double x) { values[slot[k++]] += x; }
};

}  // namespace

FlatP2D::FlatP2D(const battery::CellParams& c, Mesh m, double soc0, double current_A)
    : Nn(m.n_neg), Ns(m.n_sep), Np(m.n_pos), Nr(m.n_r), Nx(m.n_neg + m.n_sep + m.n_pos), c_(c), I_(current_A),
      soc0_(soc0) {
  // Unknowns.
  int o = 0;
  auto take = [&](int count) { const int at = o; o += count; return at; };
  o_csn_ = take(Nn * Nr), o_csp_ = take(Np * Nr), o_ce_ = take(Nx), o_phie_ = take(Nx), o_phisn_ = take(Nn),
  o_phisp_ = take(Np), o_jn_ = take(Nn), o_jp_ = take(Np), o_thsen_ = take(Nn), o_thsep_ = take(Np),
  o_thn_ = take(Nn), o_thp_ = take(Np), o_v_ = take(4);  // v, i, soc, soc_n
  n_ = o;
  // Rows.
  int r = 0;
  auto row = [&](int count) { const int at = r; r += count; return at; };
  r_solid_n_ = row(Nn * Nr), r_solid_p_ = row(Np * Nr), r_elyte_ = row(Nx), r_ionic_ = row(Nx - 1), r_eln_ = row(Nn),
  r_elp_ = row(Np), r_bvn_ = row(Nn), r_bvp_ = row(Np), r_surfn_ = row(Nn), r_surfp_ = row(Np), r_bulkn_ = row(Nn),
  r_bulkp_ = row(Np), r_term_n_ = row(1), r_voltage_ = row(1), r_current_ = row(1), r_soc_ = row(1), r_soc_n_ = row(1);
  if (r != n_) throw std::logic_error("FlatP2D: rows != unknowns");

  nominal_.assign(n_, 1.0);
  differential_.assign(n_, 0);
  for (int k = 0; k < (Nn + Np) * Nr; ++k) nominal_[o_csn_ + k] = 1e4, differential_[o_csn_ + k] = 1;
  for (int k = 0; k < Nx; ++k) nominal_[o_ce_ + k] = 1e3, differential_[o_ce_ + k] = 1;
  for (int k = 0; k < 2 * (Nn + Np); ++k) nominal_[o_thsen_ + k] = 0.5;  // theta_se and theta (bulk); others 1
  // Constants of P2DCell::equations, computed once.
  f_ = kFaraday / (kGas * c.T);
  a_s_n_ = battery::specific_area(c.neg, c.a_s_from_eps_e);
  a_s_p_ = battery::specific_area(c.pos, c.a_s_from_eps_e);
  dxn_ = c.neg.L / Nn, dxs_ = c.L_sep / Ns, dxp_ = c.pos.L / Np;
  diff_pot_ = 2.0 * kGas * c.T / kFaraday * (1.0 - c.t_plus);
  dl_ = 1e-6 * c.c_e0;
  // P2DCell's radial grid (radial_grid.hpp), scaled to the particle: shell
  // volume R^3/3 w_k (4 pi dropped), face coefficient D R g_k.
  const battery::RadialGrid grid = battery::radial_grid(Nr, m.r_spacing, m.r_stretch, m.r_t_min);
  auto particle = [&](const battery::ElectrodeParams& e) {
    Particle p;
    p.R = e.R_s, p.D = e.D_s, p.c_max = e.c_s_max, p.v_total = e.R_s * e.R_s * e.R_s / 3.0;
    p.vol.resize(Nr), p.inv_vol.resize(Nr), p.g.assign(Nr, 0.0);
    for (int k = 0; k < Nr; ++k) {
      p.vol[k] = p.v_total * grid.weight[k];
      p.inv_vol[k] = 1.0 / p.vol[k];
      p.g[k] = p.D * p.R * grid.conductance[k];
    }
    return p;
  };
  pn_ = particle(c.neg), pp_ = particle(c.pos);
  x_.resize(Nx);
  for (int k = 0; k < Nx; ++k) {
    XCell& x = x_[k];
    if (k < Nn) x = {0, k, dxn_, c.neg.eps_e, a_s_n_, 0, 0};
    else if (k < Nn + Ns) x = {1, k - Nn, dxs_, c.eps_e_sep, 0.0, 0, 0};
    else x = {2, k - Nn - Ns, dxp_, c.pos.eps_e, a_s_p_, 0, 0};
    x.eps_brug = std::pow(x.eps_e, c.bruggeman);
    x.rd = x.dx / (2.0 * x.eps_brug * c.D_e);
  }
  kap_.resize(Nx), dkap_.resize(Nx), lnc_.resize(Nx), dlnc_.resize(Nx);

  // The pattern: run the Jacobian once in recording mode, then sort into
  // CSC; slot_[k] is where the k-th add lands (repeated (row, col) pairs,
  // such as a face flux added to the row it already writes, share a slot).
  std::vector<double> y(n_), yp(n_);
  start(y.data(), yp.data());
  PatternSink rec;
  jacobian_entries(y.data(), 1.0, rec);
  std::vector<std::pair<int64_t, int64_t>> sorted = rec.entries;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  colptr_.assign(n_ + 1, 0);
  rowind_.resize(sorted.size());
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    ++colptr_[sorted[k].first + 1];
    rowind_[k] = sorted[k].second;
  }
  for (int j = 0; j < n_; ++j) colptr_[j + 1] += colptr_[j];
  slot_.resize(rec.entries.size());
  for (std::size_t k = 0; k < rec.entries.size(); ++k)
    slot_[k] = std::lower_bound(sorted.begin(), sorted.end(), rec.entries[k]) - sorted.begin();
}

std::string FlatP2D::unknown_name(int j) const {
  const std::pair<int, const char*> blocks[] = {
      {o_csn_, "c_s_n"},   {o_csp_, "c_s_p"},     {o_ce_, "c_e"},         {o_phie_, "phi_e"}, {o_phisn_, "phi_s_n"},
      {o_phisp_, "phi_s_p"}, {o_jn_, "i_int_n"},  {o_jp_, "i_int_p"},     {o_thsen_, "theta_se_n"},
      {o_thsep_, "theta_se_p"}, {o_thn_, "theta_n"}, {o_thp_, "theta_p"}, {o_v_, ""}};
  static const char* const scalars[] = {"v", "i", "soc", "soc_n"};
  if (j >= o_v_) return std::string("cell.") + scalars[j - o_v_];
  int b = 0;
  while (blocks[b + 1].first <= j) ++b;
  return std::string("cell.") + blocks[b].second + "[" + std::to_string(j - blocks[b].first) + "]";
}

std::string FlatP2D::row_name(int r) const {
  const std::pair<int, const char*> blocks[] = {
      {r_solid_n_, "solid_diffusion_n"}, {r_solid_p_, "solid_diffusion_p"}, {r_elyte_, "electrolyte_diffusion"},
      {r_ionic_, "ionic_charge"},        {r_eln_, "electronic_charge_n"},   {r_elp_, "electronic_charge_p"},
      {r_bvn_, "butler_volmer_n"},       {r_bvp_, "butler_volmer_p"},       {r_surfn_, "surface_n"},
      {r_surfp_, "surface_p"},           {r_bulkn_, "bulk_n"},              {r_bulkp_, "bulk_p"},
      {r_term_n_, ""}};
  static const char* const scalars[] = {"terminal_n", "voltage", "current", "soc_cathode", "soc_anode"};
  if (r >= r_term_n_) return std::string("cell.") + scalars[r - r_term_n_];
  int b = 0;
  while (blocks[b + 1].first <= r) ++b;
  return std::string("cell.") + blocks[b].second + "[" + std::to_string(r - blocks[b].first) + "]";
}

void FlatP2D::start(double* y, double* yp) const {
  const double tn = c_.neg.theta_0 + soc0_ * (c_.neg.theta_100 - c_.neg.theta_0);
  const double tp = c_.pos.theta_0 + soc0_ * (c_.pos.theta_100 - c_.pos.theta_0);
  const double un = battery::U_n(tn), up = battery::U_p(tp), v0 = 0.0;  // n.v = ground
  std::fill(y, y + n_, 0.0);
  std::fill(yp, yp + n_, 0.0);
  for (int k = 0; k < Nn * Nr; ++k) y[o_csn_ + k] = tn * c_.neg.c_s_max;
  for (int k = 0; k < Np * Nr; ++k) y[o_csp_ + k] = tp * c_.pos.c_s_max;
  for (int k = 0; k < Nx; ++k) y[ce(k)] = c_.c_e0, y[phie(k)] = v0 - un;
  for (int q = 0; q < Nn; ++q) y[phis_n(q)] = v0, y[th_se_n(q)] = y[th_n(q)] = tn;
  for (int q = 0; q < Np; ++q) y[phis_p(q)] = v0 + up - un, y[th_se_p(q)] = y[th_p(q)] = tp;
  y[o_v_] = up - un;
  y[o_v_ + 2] = y[o_v_ + 3] = soc0_;
}

void FlatP2D::residual(const double* y, const double* yp, double* r) const {
  const double F = kFaraday, I = I_, Ia = 1.0 / c_.area;
  // ---- eq. (8): solid diffusion, surface and bulk stoichiometries (P2DCell::particles).
  auto particles = [&](const Particle& P, int o_cs, int o_j, int o_thse, int o_th, int r_solid, int r_surf,
                       int r_bulk, int cells) {
    for (int q = 0; q < cells; ++q) {
      const double* cs = y + o_cs + q * Nr;
      double* row = r + r_solid + q * Nr;
      double mass = 0.0;
      for (int k = 0; k < Nr; ++k) {
        row[k] = yp[o_cs + q * Nr + k];
        if (k > 0) {
          const double Q = -P.g[k] * (cs[k] - cs[k - 1]);
          row[k - 1] += Q * P.inv_vol[k - 1];
          row[k] -= Q * P.inv_vol[k];
        }
        mass += P.vol[k] * cs[k];
      }
      row[Nr - 1] += P.R * P.R * y[o_j + q] / (F * P.vol[Nr - 1]);
      r[r_surf + q] = y[o_thse + q] - cs[Nr - 1] / P.c_max;
      r[r_bulk + q] = y[o_th + q] - mass / (P.v_total * P.c_max);
    }
  };
  particles(pn_, o_csn_, o_jn_, o_thsen_, o_thn_, r_solid_n_, r_surfn_, r_bulkn_, Nn);
  particles(pp_, o_csp_, o_jp_, o_thsep_, o_thp_, r_solid_p_, r_surfp_, r_bulkp_, Np);

  // ---- eqs. (9)-(11): Butler-Volmer (P2DCell::kinetics).
  const double aa = c_.alpha_a, ac = c_.alpha_c, d_th = 1e-6;
  auto kinetics = [&](bool negative, int o_phis, int o_j, int o_thse, int r_bv, int x0, int cells, double k_rate,
                      double c_max) {
    for (int q = 0; q < cells; ++q) {
      const double th = sp(y[o_thse + q], d_th), vac = sp(1.0 - y[o_thse + q], d_th), cel = sp(y[ce(x0 + q)], dl_);
      const double U = negative ? battery::U_n(th) : battery::U_p(th);
      const double eta = y[o_phis + q] - y[phie(x0 + q)] - U;
      const double i0 = k_rate * std::pow(cel, aa) * std::pow(vac * c_max, aa) * std::pow(th * c_max, ac);
      r[r_bv + q] = y[o_j + q] - i0 * (battery::limited_exp(aa * f_ * eta) - battery::limited_exp(-ac * f_ * eta));
    }
  };
  kinetics(true, o_phisn_, o_jn_, o_thsen_, r_bvn_, 0, Nn, c_.neg.k, c_.neg.c_s_max);
  kinetics(false, o_phisp_, o_jp_, o_thsep_, r_bvp_, Nn + Ns, Np, c_.pos.k, c_.pos.c_s_max);

  // ---- eqs. (4), (6): electronic charge (P2DCell::electronic), I/A in at x = 0, out at x = L.
  auto electronic = [&](int o_phis, int o_j, int r_el, int cells, double dx, double sigma_eff, double a_s) {
    for (int q = 0; q < cells; ++q) r[r_el + q] = a_s * dx * y[o_j + q];
    for (int q = 1; q < cells; ++q) {
      const double i_face = -sigma_eff * (y[o_phis + q] - y[o_phis + q - 1]) / dx;
      r[r_el + q - 1] += i_face;
      r[r_el + q] -= i_face;
    }
  };
  electronic(o_phisn_, o_jn_, r_eln_, Nn, dxn_, c_.neg.eps_s * c_.neg.sigma, a_s_n_);
  electronic(o_phisp_, o_jp_, r_elp_, Np, dxp_, c_.pos.eps_s * c_.pos.sigma, a_s_p_);
  r[r_eln_] -= Ia * I;
  r[r_elp_ + Np - 1] += Ia * I;

  // ---- eqs. (3), (5), (7): electrolyte mass and charge, each face flux once.
  const double mol_per_charge = (1.0 - c_.t_plus) / F;
  for (int k = 0; k < Nx; ++k) {
    const XCell& x = x_[k];
    const double cel = sp(y[ce(k)], dl_);
    kap_[k] = x.eps_brug * battery::kappa(cel, c_.kappa_exponent_coeff);
    lnc_[k] = std::log(cel);
    double source_charge = 0.0;
    if (x.region != 1) source_charge = x.a_s * x.dx * y[(x.region == 0 ? o_jn_ : o_jp_) + x.local];
    r[r_elyte_ + k] = x.eps_e * x.dx * yp[ce(k)] - mol_per_charge * source_charge;
    if (k < Nx - 1) r[r_ionic_ + k] = -source_charge;
    if (k > 0) {
      const double N_face = -(y[ce(k)] - y[ce(k - 1)]) / (x_[k - 1].rd + x.rd);
      r[r_elyte_ + k - 1] += N_face;
      r[r_elyte_ + k] -= N_face;
      const double R_face = x_[k - 1].dx / (2.0 * kap_[k - 1]) + x.dx / (2.0 * kap_[k]);
      const double i_face = -((y[phie(k)] - y[phie(k - 1)]) - diff_pot_ * (lnc_[k] - lnc_[k - 1])) / R_face;
      r[r_ionic_ + k - 1] += i_face;
      if (k < Nx - 1) r[r_ionic_ + k] -= i_face;
    }
  }

  // ---- terminals with n.v = 0 and the constant current; soc definitions.
  r[r_term_n_] = -(y[phis_n(0)] + Ia * I * dxn_ / (2.0 * c_.neg.eps_s * c_.neg.sigma));
  r[r_voltage_] = y[o_v_] - (y[phis_p(Np - 1)] - Ia * I * dxp_ / (2.0 * c_.pos.eps_s * c_.pos.sigma) - c_.R_f * Ia * I);
  r[r_current_] = y[o_v_ + 1] - I;
  double mean_p = 0.0, mean_n = 0.0;
  for (int q = 0; q < Np; ++q) mean_p += y[th_p(q)];
  for (int q = 0; q < Nn; ++q) mean_n += y[th_n(q)];
  r[r_soc_] = y[o_v_ + 2] - (c_.pos.theta_0 - mean_p / double(Np)) / (c_.pos.theta_0 - c_.pos.theta_100);
  r[r_soc_n_] = y[o_v_ + 3] - (mean_n / double(Nn) - c_.neg.theta_0) / (c_.neg.theta_100 - c_.neg.theta_0);
}

// The Jacobian as a stream of add(row, col, value): the same code gives the
// pattern (recording) and the values (filling), so the two cannot disagree.
// Every add happens whatever y is (no value-dependent branch skips one).
template <class Sink>
void FlatP2D::jacobian_entries(const double* y, double cj, Sink& add) const {
  const double F = kFaraday;
  // Particles: linear.
  auto particles = [&](const Particle& P, int o_cs, int o_j, int o_thse, int o_th, int r_solid, int r_surf,
                       int r_bulk, int cells) {
    for (int q = 0; q < cells; ++q) {
      const int c0 = o_cs + q * Nr, r0 = r_solid + q * Nr;
      for (int k = 0; k < Nr; ++k) {
        add(r0 + k, c0 + k, cj);
        if (k > 0) {  // Q = -g (c_k - c_{k-1}): row k-1 += Q / V_{k-1}, row k -= Q / V_k
          const double g = P.g[k];
          add(r0 + k - 1, c0 + k, -g * P.inv_vol[k - 1]);
          add(r0 + k - 1, c0 + k - 1, g * P.inv_vol[k - 1]);
          add(r0 + k, c0 + k, g * P.inv_vol[k]);
          add(r0 + k, c0 + k - 1, -g * P.inv_vol[k]);
        }
      }
      add(r0 + Nr - 1, o_j + q, P.R * P.R / (F * P.vol[Nr - 1]));
      add(r_surf + q, o_thse + q, 1.0);
      add(r_surf + q, c0 + Nr - 1, -1.0 / P.c_max);
      add(r_bulk + q, o_th + q, 1.0);
      for (int k = 0; k < Nr; ++k) add(r_bulk + q, c0 + k, -P.vol[k] / (P.v_total * P.c_max));
    }
  };
  particles(pn_, o_csn_, o_jn_, o_thsen_, o_thn_, r_solid_n_, r_surfn_, r_bulkn_, Nn);
  particles(pp_, o_csp_, o_jp_, o_thsep_, o_thp_, r_solid_p_, r_surfp_, r_bulkp_, Np);

  // Butler-Volmer: row = j - i0(theta, c_e) E(eta), eta = phi_s - phi_e - U(theta).
  const double aa = c_.alpha_a, ac = c_.alpha_c, d_th = 1e-6;
  auto kinetics = [&](bool negative, int o_phis, int o_j, int o_thse, int r_bv, int x0, int cells, double k_rate,
                      double c_max) {
    for (int q = 0; q < cells; ++q) {
      const double xs = y[o_thse + q], xc = y[ce(x0 + q)];
      const double th = sp(xs, d_th), dth = dsp(xs, d_th);
      const double vac = sp(1.0 - xs, d_th), dvac = -dsp(1.0 - xs, d_th);
      const double cel = sp(xc, dl_), dcel = dsp(xc, dl_);
      const double U = negative ? battery::U_n(th) : battery::U_p(th);
      const double dU = negative ? dU_n(th) : dU_p(th);
      const double eta = y[o_phis + q] - y[phie(x0 + q)] - U;
      const double i0 = k_rate * std::pow(cel, aa) * std::pow(vac * c_max, aa) * std::pow(th * c_max, ac);
      const double A = aa * f_ * eta, B = -ac * f_ * eta;
      const double E = battery::limited_exp(A) - battery::limited_exp(B);
      const double dE = aa * f_ * dlimited_exp(A) + ac * f_ * dlimited_exp(B);  // dE/deta
      const int row = r_bv + q;
      add(row, o_j + q, 1.0);
      add(row, o_phis + q, -i0 * dE);
      add(row, phie(x0 + q), i0 * dE);
      const double di0_dth = i0 * (aa * dvac / vac + ac * dth / th);
      add(row, o_thse + q, -(di0_dth * E + i0 * dE * (-dU * dth)));
      add(row, ce(x0 + q), -(i0 * aa * dcel / cel) * E);
    }
  };
  kinetics(true, o_phisn_, o_jn_, o_thsen_, r_bvn_, 0, Nn, c_.neg.k, c_.neg.c_s_max);
  kinetics(false, o_phisp_, o_jp_, o_thsep_, r_bvp_, Nn + Ns, Np, c_.pos.k, c_.pos.c_s_max);

  // Electronic charge: linear.
  auto electronic = [&](int o_phis, int o_j, int r_el, int cells, double dx, double sigma_eff, double a_s) {
    for (int q = 0; q < cells; ++q) add(r_el + q, o_j + q, a_s * dx);
    const double s = sigma_eff / dx;  // i_face = -s (phi_q - phi_{q-1})
    for (int q = 1; q < cells; ++q) {
      add(r_el + q - 1, o_phis + q, -s);
      add(r_el + q - 1, o_phis + q - 1, s);
      add(r_el + q, o_phis + q, s);
      add(r_el + q, o_phis + q - 1, -s);
    }
  };
  electronic(o_phisn_, o_jn_, r_eln_, Nn, dxn_, c_.neg.eps_s * c_.neg.sigma, a_s_n_);
  electronic(o_phisp_, o_jp_, r_elp_, Np, dxp_, c_.pos.eps_s * c_.pos.sigma, a_s_p_);

  // Electrolyte: conductivities and log c_e per cell, then each face once.
  const double mol_per_charge = (1.0 - c_.t_plus) / F;
  for (int k = 0; k < Nx; ++k) {
    const double cel = sp(y[ce(k)], dl_), dcel = dsp(y[ce(k)], dl_);
    kap_[k] = x_[k].eps_brug * battery::kappa(cel, c_.kappa_exponent_coeff);
    dkap_[k] = x_[k].eps_brug * dkappa(cel, c_.kappa_exponent_coeff) * dcel;
    lnc_[k] = std::log(cel);
    dlnc_[k] = dcel / cel;
  }
  for (int k = 0; k < Nx; ++k) {
    const XCell& x = x_[k];
    add(r_elyte_ + k, ce(k), cj * x.eps_e * x.dx);
    if (x.region != 1) {
      const int j = (x.region == 0 ? o_jn_ : o_jp_) + x.local;
      add(r_elyte_ + k, j, -mol_per_charge * x.a_s * x.dx);
      if (k < Nx - 1) add(r_ionic_ + k, j, -x.a_s * x.dx);
    }
    if (k == 0) continue;
    const double h = 1.0 / (x_[k - 1].rd + x.rd);  // N = -h (c_k - c_{k-1})
    add(r_elyte_ + k - 1, ce(k), -h);
    add(r_elyte_ + k - 1, ce(k - 1), h);
    add(r_elyte_ + k, ce(k), h);
    add(r_elyte_ + k, ce(k - 1), -h);
    // i = -num / R, num = dphi - diff_pot dlnc, R = dx_{k-1} / (2 kap_{k-1}) + dx_k / (2 kap_k).
    const double R = x_[k - 1].dx / (2.0 * kap_[k - 1]) + x.dx / (2.0 * kap_[k]);
    const double num = (y[phie(k)] - y[phie(k - 1)]) - diff_pot_ * (lnc_[k] - lnc_[k - 1]);
    const double dR_k = -x.dx * dkap_[k] / (2.0 * kap_[k] * kap_[k]);
    const double dR_km = -x_[k - 1].dx * dkap_[k - 1] / (2.0 * kap_[k - 1] * kap_[k - 1]);
    const double di_dphi_k = -1.0 / R, di_dphi_km = 1.0 / R;
    const double di_dc_k = diff_pot_ * dlnc_[k] / R + num / (R * R) * dR_k;
    const double di_dc_km = -diff_pot_ * dlnc_[k - 1] / R + num / (R * R) * dR_km;
    for (int side = 0; side < 2; ++side) {  // ionic[k-1] += i, ionic[k] -= i (the last cell has no ionic row)
      if (side == 1 && k == Nx - 1) break;
      const int row = r_ionic_ + k - 1 + side;
      const double s = side == 0 ? 1.0 : -1.0;
      add(row, phie(k), s * di_dphi_k);
      add(row, phie(k - 1), s * di_dphi_km);
      add(row, ce(k), s * di_dc_k);
      add(row, ce(k - 1), s * di_dc_km);
    }
  }

  // Terminals and soc rows: linear.
  add(r_term_n_, phis_n(0), -1.0);
  add(r_voltage_, o_v_, 1.0);
  add(r_voltage_, phis_p(Np - 1), -1.0);
  add(r_current_, o_v_ + 1, 1.0);
  add(r_soc_, o_v_ + 2, 1.0);
  for (int q = 0; q < Np; ++q) add(r_soc_, th_p(q), 1.0 / double(Np) / (c_.pos.theta_0 - c_.pos.theta_100));
  add(r_soc_n_, o_v_ + 3, 1.0);
  for (int q = 0; q < Nn; ++q) add(r_soc_n_, th_n(q), -1.0 / double(Nn) / (c_.neg.theta_100 - c_.neg.theta_0));
}

void FlatP2D::jacobian(const double* y, double cj, double* values) const {
  std::fill(values, values + nnz(), 0.0);
  FillSink fill{values, slot_.data()};
  jacobian_entries(y, cj, fill);
}

// P2DCell's 7: the cut-offs, then each range bound's lowest margin over the cells.
void FlatP2D::roots(const double* y, double* g) const {
  g[0] = y[o_v_] - v_min_;
  g[1] = v_max_ - y[o_v_];
  double n_lo = y[th_se_n(0)], n_hi = n_lo, p_lo = y[th_se_p(0)], p_hi = p_lo, c_lo = y[ce(0)];
  for (int q = 1; q < Nn; ++q) n_lo = std::min(n_lo, y[th_se_n(q)]), n_hi = std::max(n_hi, y[th_se_n(q)]);
  for (int q = 1; q < Np; ++q) p_lo = std::min(p_lo, y[th_se_p(q)]), p_hi = std::max(p_hi, y[th_se_p(q)]);
  for (int k = 1; k < Nx; ++k) c_lo = std::min(c_lo, y[ce(k)]);
  g[2] = n_lo - theta_margin_;
  g[3] = 1.0 - theta_margin_ - n_hi;
  g[4] = p_lo - theta_margin_;
  g[5] = 1.0 - theta_margin_ - p_hi;
  g[6] = c_lo - c_e_min_;
}

// ---------------------------------------------------------------- IDA + KLU
namespace {

struct Driver {
  const FlatP2D* model;
  bool all_roots;
};

int flat_residual(sunrealtype, N_Vector y, N_Vector yp, N_Vector r, void* user) {
  const auto* d = static_cast<Driver*>(user);
  double* out = N_VGetArrayPointer(r);
  d->model->residual(N_VGetArrayPointer(y), N_VGetArrayPointer(yp), out);
  for (int i = 0, n = d->model->size(); i < n; ++i)
    if (!std::isfinite(out[i])) return 1;  // recoverable, as the framework's
  return 0;
}

int flat_jacobian(sunrealtype, sunrealtype cj, N_Vector y, N_Vector, N_Vector, SUNMatrix J, void* user, N_Vector,
                  N_Vector, N_Vector) {
  const FlatP2D& m = *static_cast<Driver*>(user)->model;
  // IDA zeroes the whole sparse matrix, index arrays included, before each call.
  std::copy(m.colptr().begin(), m.colptr().end(), SUNSparseMatrix_IndexPointers(J));
  std::copy(m.rowind().begin(), m.rowind().end(), SUNSparseMatrix_IndexValues(J));
  m.jacobian(N_VGetArrayPointer(y), cj, SUNSparseMatrix_Data(J));
  return 0;
}

int flat_roots(sunrealtype, N_Vector y, N_Vector, sunrealtype* g, void* user) {
  const auto* d = static_cast<Driver*>(user);
  const double* yy = N_VGetArrayPointer(y);
  if (d->all_roots) d->model->roots(yy, g);
  else g[0] = yy[d->model->v()] - 2.8;
  return 0;
}

}  // namespace

FlatRunResult run_flat_discharge(const FlatP2D& m, const FlatRunOptions& o) {
  const int n = m.size();
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  N_Vector y = N_VNew_Serial(n, ctx), yp = N_VNew_Serial(n, ctx), atol = N_VNew_Serial(n, ctx),
           id = N_VNew_Serial(n, ctx);
  // The same compiled vector kernels as the framework's solver, so that the
  // comparison measures the model code, not Debian's unoptimised SUNDIALS loops.
  install_fast_serial_ops(y);
  install_fast_serial_ops(yp);
  m.start(N_VGetArrayPointer(y), N_VGetArrayPointer(yp));
  if (o.y0) std::copy(o.y0, o.y0 + n, N_VGetArrayPointer(y));
  if (o.yp0) std::copy(o.yp0, o.yp0 + n, N_VGetArrayPointer(yp));
  for (int j = 0; j < n; ++j) {
    NV_Ith_S(atol, j) = o.atol * m.nominal()[j];
    NV_Ith_S(id, j) = m.differential()[j] ? 1.0 : 0.0;
  }
  Driver driver{&m, o.all_roots};
  void* ida = IDACreate(ctx);
  SUNMatrix J = SUNSparseMatrix(n, n, m.nnz(), CSC_MAT, ctx);
  SUNLinearSolver LS = SUNLinSol_KLU(y, J, ctx);
  SUNLinSol_KLUSetOrdering(LS, o.klu_ordering);
  auto cleanup = [&] {
    IDAFree(&ida);
    SUNLinSolFree(LS);
    SUNMatDestroy(J);
    for (N_Vector v : {y, yp, atol, id}) N_VDestroy(v);
    SUNContext_Free(&ctx);
  };
  auto check = [&](int flag, const char* what) {
    if (flag < 0) {
      cleanup();
      throw std::runtime_error(std::string("flat P2D: ") + what + " failed with flag " + std::to_string(flag));
    }
  };
  check(IDAInit(ida, flat_residual, 0.0, y, yp), "IDAInit");
  check(IDASVtolerances(ida, o.rtol, atol), "IDASVtolerances");
  check(IDASetUserData(ida, &driver), "IDASetUserData");
  check(IDASetId(ida, id), "IDASetId");
  check(IDARootInit(ida, o.all_roots ? m.root_count() : 1, flat_roots), "IDARootInit");
  check(IDASetLinearSolver(ida, LS, J), "IDASetLinearSolver");
  check(IDASetJacFn(ida, flat_jacobian), "IDASetJacFn");
  check(IDASetMaxNumSteps(ida, 500000), "IDASetMaxNumSteps");
  check(IDASetStopTime(ida, o.t_end), "IDASetStopTime");
  // Algebraic y and differential y' (IDACalcIC keeps the algebraic y'), as
  // the framework's call after its own Newton; from the uniform start
  // IDACalcIC converges from the OCP potentials by itself, leaving y_a' = 0.
  check(IDACalcIC(ida, IDA_YA_YDP_INIT, 0.01 * o.output_interval), "IDACalcIC");
  check(IDAGetConsistentIC(ida, y, yp), "IDAGetConsistentIC");
  FlatRunResult res;
  double t = 0.0, tout = 0.0;
  while (t < o.t_end) {
    tout = std::min(tout + o.output_interval, o.t_end);
    const int flag = IDASolve(ida, tout, &t, y, yp, IDA_NORMAL);
    check(flag, "IDASolve");
    if (flag == IDA_ROOT_RETURN) {
      std::vector<int> found(o.all_roots ? m.root_count() : 1);  // once per run, at the stop
      IDAGetRootInfo(ida, found.data());
      res.cut_off = found[0] != 0;
      break;
    }
    if (flag == IDA_TSTOP_RETURN) break;
  }
  res.t_stop = t;
  res.v_end = NV_Ith_S(y, m.v());
  IDAGetNumSteps(ida, &res.steps);
  IDAGetNumResEvals(ida, &res.residual_evals);
  IDAGetNumJacEvals(ida, &res.jacobian_evals);
  IDAGetNumGEvals(ida, &res.root_evals);
  IDAGetNumNonlinSolvIters(ida, &res.nonlinear_iterations);
  cleanup();
  return res;
}

}  // namespace fchps::flat
