// The SPMe filter model (components/battery/spme.hpp): open-circuit limit,
// the electrolyte's lithium conserved to round-off and polarised the right
// way, its steady profile against the exact one of the uniform-reaction
// electrolyte, the AD Jacobians the EKF uses against finite differences,
// and its voltage against the P2D cell beside the SPM with anode lag it
// extends.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>

#include "fchps/components/battery/smith_cell.hpp"
#include "fchps/components/battery/spme.hpp"
#include "fchps/framework/dual.hpp"
#include "components/battery/cell_support.hpp"
#include "support.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

using Spme = battery::SpmeModel<11, 3, 2, 3>;
using Lag = battery::SpmWithAnodeLag<11>;

// Classical RK4 of a filter model's f at constant current.
template <class M>
void integrate(const M& m, std::array<double, M::nx>& x, double I, double t, double dt) {
  const int steps = std::max(1, int(std::ceil(t / dt)));
  const double h = t / steps, u[1] = {I};
  std::array<double, M::nx> k1, k2, k3, k4, y;
  for (int s = 0; s < steps; ++s) {
    m.f(x.data(), u, k1.data());
    for (int i = 0; i < M::nx; ++i) y[i] = x[i] + 0.5 * h * k1[i];
    m.f(y.data(), u, k2.data());
    for (int i = 0; i < M::nx; ++i) y[i] = x[i] + 0.5 * h * k2[i];
    m.f(y.data(), u, k3.data());
    for (int i = 0; i < M::nx; ++i) y[i] = x[i] + h * k3[i];
    m.f(y.data(), u, k4.data());
    for (int i = 0; i < M::nx; ++i) x[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
}
template <class M>
double voltage(const M& m, const std::array<double, M::nx>& x, double I) {
  double y[1];
  const double u[1] = {I};
  m.h(x.data(), u, y);
  return y[0];
}

TEST(Spme, OpenCircuitIsTheSpmsAndTheElectrolyteRests) {
  const auto p = battery::smith_cell();
  for (double soc : {1.0, 0.5, 0.1}) {
    const Spme m = Spme::from(p, soc);
    auto x = m.uniform_state(soc);
    EXPECT_NEAR(voltage(m, x, 0.0), battery::ocv_at_soc(p, soc), 1e-9) << soc;
    std::array<double, Spme::nx> dx;
    const double u[1] = {0.0};
    m.f(x.data(), u, dx.data());
    for (double d : dx) EXPECT_EQ(d, 0.0);
  }
}

// 3C for 10 min: the electrolyte inventory holds to round-off, the anode
// side is enriched, the cathode side depleted, and the cathode particle and
// anode lag are exactly the SPM's (the electrolyte only adds states).
TEST(Spme, ElectrolyteConservesLithiumAndPolarisesAcrossTheCell) {
  const auto p = battery::smith_cell();
  const Spme m = Spme::from(p, 1.0);
  auto x = m.uniform_state(1.0);
  const Lag lag = m.lag;
  auto xl = lag.uniform_state(1.0);
  const double inventory0 = m.electrolyte_inventory(x.data());
  integrate(m, x, 18.0, 600.0, 0.5);
  integrate(lag, xl, 18.0, 600.0, 0.5);
  EXPECT_NEAR(m.electrolyte_inventory(x.data()) / inventory0, 1.0, 1e-13);
  for (int k = 0; k <= 11; ++k) EXPECT_EQ(x[k], xl[k]) << k;
  const double* u = x.data() + Spme::ce0_index;
  for (int k = 1; k < Spme::Ne; ++k) EXPECT_LT(u[k], u[k - 1]) << k;  // falls from x = 0 to L
  EXPECT_GT(u[0], 1.05);
  EXPECT_LT(u[Spme::Ne - 1], 0.95);
  // The concentration overpotential lowers V on discharge.
  std::array<double, Spme::nx> rested = x;
  for (int k = 0; k < Spme::Ne; ++k) rested[Spme::ce0_index + k] = 1.0;
  EXPECT_LT(voltage(m, x, 18.0), voltage(m, rested, 18.0) - 1e-3);
}

// At constant current the uniform-reaction electrolyte tends to a steady
// profile with the source balanced by diffusion: in the anode
// eps^b D c'' = -s_n (s_n = (1 - t+) I / (F A L_n)), linear in the
// separator, eps^b D c'' = +s_p in the cathode, no flux at either end, and
// the mean fixed. Its cell averages are what the finite volumes must reach
// (the face fluxes are exact for a uniform source per cell; what remains is
// the two-point difference of a quadratic, second order): checked on 3/2/3
// cells (the filter's) and 12/8/12 cells.
template <int Nn, int Ns, int Np>
double steady_profile_error() {
  using M = battery::SpmeModel<11, Nn, Ns, Np>;
  const auto p = battery::smith_cell();
  const M m = M::from(p, 1.0);
  auto x = m.uniform_state(1.0);
  const double I = 6.0;
  integrate(m, x, I, 1500.0, 0.05);  // L^2 / D_eff ~ 80 s: steady; dt within RK4's limit on 12/8/12 cells
  const double F = battery::kFaraday, A = p.area, c0 = p.c_e0;
  const double Ln = p.neg.L, Ls = p.L_sep, Lp = p.pos.L;
  const double Dn = std::pow(p.neg.eps_e, p.bruggeman) * p.D_e, Ds = std::pow(p.eps_e_sep, p.bruggeman) * p.D_e,
               Dp = std::pow(p.pos.eps_e, p.bruggeman) * p.D_e;
  const double sn = (1 - p.t_plus) * I / (F * A * Ln), sp = (1 - p.t_plus) * I / (F * A * Lp);
  // Flux N(x) = sn x in the anode, sn Ln in the separator, sn Ln - sp (x - Ln - Ls) in the cathode; c' = -N / D.
  auto c = [&](double xx) {  // up to a constant, c(0) = 0
    if (xx <= Ln) return -sn * xx * xx / (2 * Dn);
    const double cn = -sn * Ln * Ln / (2 * Dn);
    if (xx <= Ln + Ls) return cn - sn * Ln * (xx - Ln) / Ds;
    const double cs = cn - sn * Ln * Ls / Ds, z = xx - Ln - Ls;
    return cs - (sn * Ln * z - sp * z * z / 2) / Dp;
  };
  // Cell averages (Simpson on each cell: exact for the quadratics).
  std::array<double, M::Ne> avg{};
  double mean = 0, volume = 0;
  for (int k = 0; k < M::Ne; ++k) {
    double x0 = 0;
    for (int i = 0; i < k; ++i) x0 += m.dx(i);
    const double x1 = x0 + m.dx(k);
    avg[k] = (c(x0) + 4 * c(0.5 * (x0 + x1)) + c(x1)) / 6;
    mean += m.eps(k) * m.dx(k) * avg[k];
    volume += m.eps(k) * m.dx(k);
  }
  double worst = 0, span = 0;
  for (int k = 0; k < M::Ne; ++k) {
    const double exact = c0 + avg[k] - mean / volume;
    worst = std::max(worst, std::abs(c0 * x[M::ce0_index + k] - exact));
    span = std::max(span, std::abs(exact - c0));
  }
  return worst / span;
}

TEST(Spme, SteadyElectrolyteProfileConvergesToTheExactOne) {
  const double coarse = steady_profile_error<3, 2, 3>(), fine = steady_profile_error<12, 8, 12>();
  std::cout << "1C steady electrolyte: largest cell error / largest polarisation: 3/2/3 cells " << coarse
            << ", 12/8/12 cells " << fine << "\n";
  EXPECT_LT(coarse, 0.1);
  EXPECT_LT(fine, coarse / 8);  // 4x finer: second order, with margin
}

TEST(Spme, AdJacobiansMatchFiniteDifferences) {
  const Spme m = Spme::from(battery::smith_cell(), 1.0);
  auto x = m.uniform_state(1.0);
  integrate(m, x, 18.0, 300.0, 0.5);  // gradients in r and x
  for (double I : {0.0, 18.0, -30.0}) {
    const double u[1] = {I};
    using D = Dual<Spme::nx>;
    std::array<D, Spme::nx> X, F;
    for (int i = 0; i < Spme::nx; ++i) {
      X[i] = D(x[i]);
      X[i].d[i] = 1.0;
    }
    m.f(X.data(), u, F.data());
    D Y[1];
    m.h(X.data(), u, Y);
    for (int j = 0; j < Spme::nx; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
      auto xp = x, xm = x;
      xp[j] += h, xm[j] -= h;
      std::array<double, Spme::nx> fp, fm;
      m.f(xp.data(), u, fp.data());
      m.f(xm.data(), u, fm.data());
      for (int i = 0; i < Spme::nx; ++i) {
        const double fd = (fp[i] - fm[i]) / (2 * h);
        EXPECT_NEAR(F[i].d[j], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "df" << i << "/dx" << j;
      }
      const double hd = (voltage(m, xp, I) - voltage(m, xm, I)) / (2 * h);
      EXPECT_NEAR(Y[0].d[j], hd, 1e-6 * std::max(1.0, std::abs(hd))) << "dh/dx" << j;
    }
  }
}

// Against the P2D cell (default mesh) at constant current from 100 % SOC,
// after the first 60 s (the electrolyte's own transient, ~L^2 / D_eff,
// which both reduced models start from rest like the P2D), to 81 % of the
// charge: the electrolyte takes out about half of the SPM's error (measured:
// 1.97 -> 1.05 mV at 1C, 5.7 -> 2.9 mV at 3C, 8.6 -> 4.0 mV at 5C). At 1C
// and 3C most of the rest is the cathode particle's grid: against the P2D
// on the uniform grid the filter models use, the SPMe is within 0.27 and
// 0.95 mV (SPM: 1.19 and 3.42 mV), measured by changing the mesh here.
struct Gap {
  double spm = 0, spme = 0;  // worst |V - V_P2D|
};
Gap gap(double c_rate) {
  const auto p = battery::smith_cell();
  const double I = 6.0 * c_rate, t_end = 0.9 * 0.9 * 6.0195 * 3600 / I;
  auto run = testing::simulate(build_cell_discharge(c_rate, 1.0), battery_testing::options(t_end, t_end / 100, 1e-7, 1e-9),
                               {"cell.v"});
  const Spme m = Spme::from(p, 1.0);
  const Lag lag = m.lag;
  auto x = m.uniform_state(1.0);
  auto xl = lag.uniform_state(1.0);
  Gap g;
  double t_prev = 0;
  for (std::size_t k = 0; k < run.times().size(); ++k) {
    const double t = run.times()[k];
    integrate(m, x, I, t - t_prev, 0.1);
    integrate(lag, xl, I, t - t_prev, 0.1);
    t_prev = t;
    if (t < 60.0) continue;
    const double v = run.column("cell.v")[k];
    g.spm = std::max(g.spm, std::abs(voltage(lag, xl, I) - v));
    g.spme = std::max(g.spme, std::abs(voltage(m, x, I) - v));
  }
  return g;
}

TEST(Spme, ElectrolyteTakesOutAboutHalfOfTheSpmsError) {
  for (double c_rate : {1.0, 3.0, 5.0}) {
    const Gap g = gap(c_rate);
    std::cout << c_rate << "C, 60 s to 81 % of the charge: worst |V - V_P2D| SPM with anode lag " << g.spm * 1e3
              << " mV, SPMe " << g.spme * 1e3 << " mV\n";
    EXPECT_LT(g.spme, 0.6 * g.spm) << c_rate;
  }
}

}  // namespace
}  // namespace fchps
