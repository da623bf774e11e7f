// Single-particle model (components/battery/spm.hpp): open-circuit limit,
// Coulomb counting and lithium conservation, agreement with the P2D cell at
// C/10 and 1C, the EKF model's AD Jacobians against finite differences, the
// Table 2 parameters as live members, and the SPM as a component.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "fchps/components/battery/ocv_table.hpp"
#include "fchps/components/battery/paper_filter.hpp"
#include "fchps/components/battery/smith_cell.hpp"
#include "fchps/components/battery/soc_sensitivity.hpp"
#include "fchps/components/battery/spm.hpp"
#include "fchps/components/control/ekf.hpp"
#include "components/battery/cell_support.hpp"
#include "support.hpp"
#include "fchps/systems/battery_systems.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

using battery::SingleParticleModel;

using battery_testing::options;

// Classical RK4 at constant current.
template <class M>
void integrate(const M& m, std::array<double, M::nx>& x, double I, double t, double dt) {
  const int steps = std::max(1, int(std::ceil(t / dt)));
  const double h = t / steps;
  std::array<double, M::nx> k1, k2, k3, k4, y;
  for (int s = 0; s < steps; ++s) {
    m.rhs(x.data(), I, k1.data());
    for (int i = 0; i < M::nx; ++i) y[i] = x[i] + 0.5 * h * k1[i];
    m.rhs(y.data(), I, k2.data());
    for (int i = 0; i < M::nx; ++i) y[i] = x[i] + 0.5 * h * k2[i];
    m.rhs(y.data(), I, k3.data());
    for (int i = 0; i < M::nx; ++i) y[i] = x[i] + h * k3[i];
    m.rhs(y.data(), I, k4.data());
    for (int i = 0; i < M::nx; ++i) x[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
}

template <class M>
double voltage(const M& m, const std::array<double, M::nx>& x, double I) {
  return m.voltage(x.data(), I);
}

TEST(Spm, OpenCircuitIsTheCellOcvAndParametersComeFromCellParams) {
  const auto p = battery::smith_cell();
  for (double soc : {1.0, 0.8, 0.5, 0.2, 0.0}) {
    const auto m = SingleParticleModel<4>::from(p, soc);
    const auto x = m.uniform_state(soc);
    EXPECT_NEAR(m.soc(x.data()), soc, 1e-12);
    EXPECT_NEAR(voltage(m, x, 0.0), battery::ocv_at_soc(p, soc), 1e-9) << soc;
  }
  const auto m = SingleParticleModel<4>::from(p);
  EXPECT_NEAR(m.a_s_n, 1.74e6, 1.0);
  EXPECT_NEAR(m.a_s_p, 1.5e6, 1.0);
  EXPECT_NEAR(m.capacity_Ah(), battery::window_capacity_Ah(p.pos, p.area), 1e-12);
  EXPECT_NEAR(m.R_ohm / m.A, 0.33e-3, 0.03e-3);  // lumped ohmic, against R_f / A = 1.91 mOhm
}

TEST(Spm, CoulombCountingAndLithiumConservationAreExact) {
  const auto p = battery::smith_cell();
  auto m = SingleParticleModel<4>::from(p, 1.0);
  auto x = m.uniform_state(1.0);
  const double I = 6.0, t = 1800.0;
  integrate(m, x, I, t, 5.0);
  EXPECT_NEAR(m.soc(x.data()), 1.0 - I * t / (3600 * m.capacity_Ah()), 1e-12);
  // Anode: gives up what the cathode takes, I t / F.
  const double eps_n = m.a_s_n * m.R_s_n / 3, eps_p = m.a_s_p * m.R_s_p / 3;
  const double dn = (m.theta_n_anchor - m.theta_n_bulk(x.data())) * eps_n * m.L_n * m.A * m.c_smax_n;
  const double dp = (m.theta_p_bulk(x.data()) - m.theta_p_anchor) * eps_p * m.L_p * m.A * m.c_smax_p;
  EXPECT_NEAR(dn / (I * t / battery::kFaraday), 1.0, 1e-12);
  EXPECT_NEAR(dp / (I * t / battery::kFaraday), 1.0, 1e-12);
  // Conservation holds for a perturbed a_s too (the robustness study's case).
  m.a_s_p *= 1.2;
  m.a_s_n *= 0.8;
  auto y = m.uniform_state(1.0);
  integrate(m, y, I, t, 5.0);
  const double eps_n2 = m.a_s_n * m.R_s_n / 3, eps_p2 = m.a_s_p * m.R_s_p / 3;
  EXPECT_NEAR((m.theta_n_anchor - m.theta_n_bulk(y.data())) * eps_n2 * m.L_n * m.c_smax_n,
              (m.theta_p_bulk(y.data()) - m.theta_p_anchor) * eps_p2 * m.L_p * m.c_smax_p, 1e-12);
}

// SPM against the full P2D cell (default 300-state mesh) over a constant
// current discharge from 100 % to ~10 % SOC.
struct Comparison {
  double worst = 0, rms = 0;
  double worst_at = 0;
  double at_start = 0;     // SPM - P2D at t = 0+ (signed)
  double worst_late = 0;   // after the first 10 % of the run
};
template <int Nr>
Comparison compare(double c_rate, double t_end, double interval) {
  const auto p = battery::smith_cell();
  auto run = testing::simulate(build_cell_discharge(c_rate, 1.0), options(t_end, interval, 1e-7, 1e-9), {"cell.v"});
  const auto v = run.column("cell.v");
  const auto& t = run.times();
  const auto m = SingleParticleModel<Nr>::from(p, 1.0);
  auto x = m.uniform_state(1.0);
  const double I = c_rate * 6.0;
  Comparison c;
  double t_prev = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    integrate(m, x, I, t[k] - t_prev, std::min(5.0, 0.5 / c_rate));
    t_prev = t[k];
    const double signed_e = voltage(m, x, I) - v[k], e = std::abs(signed_e);
    if (k == 0) c.at_start = signed_e;
    if (t[k] > 0.1 * t_end) c.worst_late = std::max(c.worst_late, e);
    if (e > c.worst) {
      c.worst = e;
      c.worst_at = t[k];
    }
    c.rms += e * e;
  }
  c.rms = std::sqrt(c.rms / v.size());
  return c;
}

TEST(Spm, TenthCAgreesWithTheP2DWithinFiveMillivolts) {
  const double t_end = 0.9 * 6.0195 * 3600 / 0.6;  // to 10 % SOC
  const Comparison c4 = compare<4>(0.1, t_end, 600.0), c11 = compare<11>(0.1, t_end, 600.0);
  EXPECT_LT(c4.worst, 5e-3);   // the brief's bound
  EXPECT_LT(c11.worst, 5e-3);
  EXPECT_LT(c4.worst, 1.5e-3);  // what it does (0.68 mV, at t = 0+)
  EXPECT_LT(c11.rms, 0.5e-3);
  std::cout << "C/10, 100 -> 10 % SOC: SPM(4 nodes) worst " << c4.worst * 1e3 << " mV at t = " << c4.worst_at
            << " s (t=0+: " << c4.at_start * 1e3 << " mV), after 10 %: " << c4.worst_late * 1e3 << " mV, RMS "
            << c4.rms * 1e3 << " mV; SPM(11 nodes) worst " << c11.worst * 1e3 << " mV, after 10 %: "
            << c11.worst_late * 1e3 << " mV, RMS " << c11.rms * 1e3 << " mV\n";
}

TEST(Spm, OneCAgreesWithTheP2DWithinTheStatedTolerance) {
  const double t_end = 0.9 * 6.0195 * 3600 / 6.0;
  const Comparison c4 = compare<4>(1.0, t_end, 60.0), c11 = compare<11>(1.0, t_end, 60.0);
  // Stated tolerance at 1C: 10 mV anywhere (the worst is the t = 0+ step,
  // where the quasi-steady anode profile responds instantly), 5 mV RMS.
  EXPECT_LT(c4.worst, 10e-3);
  EXPECT_LT(c11.worst, 10e-3);
  EXPECT_LT(c4.rms, 5e-3);
  EXPECT_LT(c11.rms, 2.5e-3);
  std::cout << "1C, 100 -> 10 % SOC: SPM(4 nodes) worst " << c4.worst * 1e3 << " mV at t = " << c4.worst_at
            << " s (t=0+: " << c4.at_start * 1e3 << " mV), after 10 %: " << c4.worst_late * 1e3 << " mV, RMS "
            << c4.rms * 1e3 << " mV; SPM(11 nodes) worst " << c11.worst * 1e3 << " mV at t = " << c11.worst_at
            << " s, after 10 %: " << c11.worst_late * 1e3 << " mV, RMS " << c11.rms * 1e3 << " mV\n";
}

// ---------------------------------------------------------------- EKF model
template <int Nr>
void check_jacobians(double I) {
  using M = SingleParticleModel<Nr>;
  const auto m = M::from(battery::smith_cell(), 1.0);
  auto x = m.uniform_state(1.0);
  integrate(m, x, 3 * 6.0, 900.0, 2.0);  // a state with a radial gradient
  const double u[1] = {I};
  // AD: one pass of f and h on Dual<nx> seeded with the identity.
  std::array<Dual<M::nx>, M::nx> X, F;
  for (int i = 0; i < M::nx; ++i) {
    X[i] = Dual<M::nx>(x[i]);
    X[i].d[i] = 1.0;
  }
  Dual<M::nx> Y[1];
  m.f(X.data(), u, F.data());
  m.h(X.data(), u, Y);
  double worst_f = 0, worst_h = 0, scale_f = 0;
  for (int i = 0; i < M::nx; ++i)
    for (int j = 0; j < M::nx; ++j) scale_f = std::max(scale_f, std::abs(F[i].d[j]));
  for (int j = 0; j < M::nx; ++j) {
    const double h = 1e-6;
    auto xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    std::array<double, M::nx> fp, fm;
    double yp[1], ym[1];
    m.f(xp.data(), u, fp.data());
    m.f(xm.data(), u, fm.data());
    m.h(xp.data(), u, yp);
    m.h(xm.data(), u, ym);
    for (int i = 0; i < M::nx; ++i) worst_f = std::max(worst_f, std::abs((fp[i] - fm[i]) / (2 * h) - F[i].d[j]));
    const double fd = (yp[0] - ym[0]) / (2 * h);
    worst_h = std::max(worst_h, std::abs(fd - Y[0].d[j]) / std::max(1.0, std::abs(fd)));
  }
  EXPECT_LT(worst_f / scale_f, 1e-7) << "Nr = " << Nr << ", I = " << I;
  EXPECT_LT(worst_h, 1e-6) << "Nr = " << Nr << ", I = " << I;
  // The output depends on every state (surface node through U_p, i0; all
  // through the anode's lithium balance): no unobservable direction by construction.
  for (int j = 0; j < M::nx; ++j) EXPECT_NE(Y[0].d[j], 0.0) << j;
}

TEST(SpmEkfModel, ADJacobiansMatchFiniteDifferences) {
  for (double I : {0.0, 6.0, -12.0, 30.0}) {
    check_jacobians<4>(I);
    check_jacobians<11>(I);
  }
}

TEST(SpmEkfModel, RunsInTheExtendedKalmanFilterAndRecoversSoc) {
  using M = SingleParticleModel<4>;
  using EKF = control::ExtendedKalmanFilter<M>;
  const auto p = battery::smith_cell();
  const M truth = M::from(p, 1.0);
  auto x_true = truth.uniform_state(0.9);
  // Filter started 10 % SOC off.
  EKF::Vx x0;
  const auto guess = truth.uniform_state(0.8);
  for (int i = 0; i < M::nx; ++i) x0[i] = guess[i];
  EKF::Mx P0 = EKF::Mx::Identity() * 1e-2, Qc = EKF::Mx::Identity() * 1e-12;
  EKF::My R = EKF::My::Identity() * 1e-6;
  // Anchored like the truth so that the anode bookkeeping is the same model.
  EKF ekf(truth, {.sample_time = 1.0}, x0, P0, Qc, R);
  const double I = 6.0;
  for (int k = 0; k < 600; ++k) {
    const double u = (k / 60) % 2 ? I : -0.5 * I;  // 1C discharge / C/2 charge pulses
    EKF::Vu uu;
    uu[0] = u;
    ekf.predict(uu);
    integrate(truth, x_true, u, 1.0, 0.25);
    EKF::Vy y;
    y[0] = voltage(truth, x_true, u);
    ekf.update(uu, y);
  }
  const auto xe = ekf.state();
  std::array<double, M::nx> xa;
  for (int i = 0; i < M::nx; ++i) xa[i] = xe[i];
  EXPECT_NEAR(truth.soc(xa.data()), truth.soc(x_true.data()), 1e-3);
  std::cout << "EKF on the 4-state SPM: true SOC " << truth.soc(x_true.data()) << ", estimate " << truth.soc(xa.data())
            << " (started 10 % off)\n";
}

// The filter models declare themselves affine in x, so the EKF keeps F and
// steps the mean on doubles while A is unchanged. At states and currents
// other than the first, that step is bit for bit the Dual step a fresh
// filter takes (a model that were not affine would fail here).
template <class M>
void expect_kept_steps_equal_dual_steps(const M& model) {
  using EKF = control::ExtendedKalmanFilter<M>;
  static_assert(M::affine_in_x);
  const auto x_rest = model.uniform_state(0.6);
  typename EKF::Vx x0;
  for (int i = 0; i < M::nx; ++i) x0[i] = x_rest[i];
  const EKF prototype(model, {.sample_time = 1.0}, x0, EKF::Mx::Identity() * 1e-4, EKF::Mx::Identity() * 1e-10,
                      EKF::My::Identity() * 1e-6);
  EKF warmed = prototype;
  typename EKF::Vu u;
  u[0] = 3.0;
  warmed.discrete_step(x0, u);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> shift(-0.05, 0.05), current(-40.0, 40.0);
  for (int trial = 0; trial < 20; ++trial) {
    typename EKF::Vx x = x0;
    for (int i = 0; i < M::nx; ++i) x[i] += shift(rng) * (i < M::nx - 1 ? 1.0 : 1e-3);
    u[0] = current(rng);
    const auto [x_kept, F_kept] = warmed.discrete_step(x, u);
    EKF fresh = prototype;
    const auto [x_dual, F_dual] = fresh.discrete_step(x, u);
    EXPECT_TRUE((x_kept.array() == x_dual.array()).all()) << "trial " << trial << ": the mean differs";
    EXPECT_TRUE((F_kept.array() == F_dual.array()).all()) << "trial " << trial << ": F differs";
  }
  EXPECT_EQ(warmed.steps_with_kept_jacobian(), 20);
}

TEST(SpmEkfModel, AffineFilterModelsKeepTheirStepJacobianBitForBit) {
  const auto p = battery::smith_cell();
  expect_kept_steps_equal_dual_steps(battery::PaperFilterModel{battery::PaperSpm::from(p, 0.5)});
  expect_kept_steps_equal_dual_steps(SingleParticleModel<4>::from(p, 0.5));
  expect_kept_steps_equal_dual_steps(battery::PaperSpmeModel::from(p, 0.5));
}

// The filter of the FCHPS (11 nodes plus the anode lag, Van Loan noise) on
// Dual<6> seeded by SocSensitivity: each lane equals the central difference
// of the double filter's SOC estimate in ln p, on the same measurements.
TEST(SpmEkfModel, SocSensitivityLanesMatchCentralDifferencesInLogParameters) {
  using Lag = battery::SpmWithAnodeLag<11>;
  using Sens = battery::SocSensitivity<11>;
  const auto cell = battery::smith_cell();
  const Lag nominal{SingleParticleModel<11>::from(cell, 0.6)};
  // Measurements from a "plant" the filter does not match (SOC 0.6 against a 0.5 start), 1C/C2 pulses.
  std::vector<double> u, y;
  auto x_true = nominal.spm.uniform_state(0.6);
  for (int k = 0; k < 240; ++k) {
    u.push_back((k / 40) % 2 ? 6.0 : -3.0);
    y.push_back(voltage(nominal.spm, x_true, u.back()));
    integrate(nominal.spm, x_true, u.back(), 1.0, 0.25);
  }
  const control::EkfOptions options{1.0, 10, control::EkfNoiseDiscretization::VanLoan};
  const auto start = nominal.uniform_state(0.5);
  Eigen::Matrix<double, 12, 1> x0(start.data());
  Eigen::Matrix<double, 12, 12> P0 = Eigen::Matrix<double, 12, 12>::Identity() * 1e-8;
  P0.topLeftCorner<11, 11>().array() += 0.01 * 0.01;
  const Eigen::Matrix<double, 12, 12> Qc = Eigen::Matrix<double, 12, 12>::Identity() * 1e-10;
  const Eigen::Matrix<double, 1, 1> Rd = Eigen::Matrix<double, 1, 1>::Constant(25e-6);
  auto run = [&](const auto& model) {
    using M = std::decay_t<decltype(model)>;
    using S = std::decay_t<decltype(model.spm.A)>;
    control::ExtendedKalmanFilter<M, S> ekf(model, options, x0.cast<S>(), P0.cast<S>(), Qc.cast<S>(), Rd.cast<S>());
    for (std::size_t k = 0; k < u.size(); ++k) {
      if (k > 0) ekf.predict(Eigen::Matrix<double, 1, 1>(u[k - 1]));
      ekf.update(Eigen::Matrix<double, 1, 1>(u[k]), Eigen::Matrix<double, 1, 1>(y[k]));
    }
    return nominal.spm.soc(ekf.state().data());
  };
  const auto dual = run(Sens::seeded(nominal));
  EXPECT_NEAR(dual.v, run(nominal), 1e-13);
  for (int k = 0; k < battery::kTable2Count; ++k) {
    const double h = 1e-5;
    Lag plus = nominal, minus = nominal;
    plus.spm.table2(k) *= std::exp(h);
    minus.spm.table2(k) *= std::exp(-h);
    const double fd = (run(plus) - run(minus)) / (2 * h);
    EXPECT_NEAR(dual.d[k], fd, 1e-6 * std::abs(fd) + 1e-9) << battery::kTable2Names[k];
    EXPECT_GT(std::abs(fd), 1e-4) << battery::kTable2Names[k];  // every parameter moves the estimate
  }
  // a_s and c_smax enter only through their product (eps_s = a_s R_s / 3): equal lanes.
  EXPECT_NEAR(dual.d[0], dual.d[3], 1e-12);
  EXPECT_NEAR(dual.d[1], dual.d[4], 1e-12);
}

TEST(SpmEkfModel, TableTwoParametersAreLiveMembers) {
  using M = SingleParticleModel<4>;
  const M base = M::from(battery::smith_cell(), 1.0);
  auto run = [](const M& m) {
    auto x = m.uniform_state(1.0);
    integrate(m, x, 6.0, 1200.0, 5.0);
    return std::pair{m.soc(x.data()), voltage(m, x, 6.0)};
  };
  const auto [soc0, v0] = run(base);
  double M::*members[] = {&M::c_smax_p, &M::c_smax_n, &M::D_s_n, &M::a_s_p, &M::a_s_n, &M::A};
  const char* names[] = {"c_smax_p", "c_smax_n", "D_s_n", "a_s_p", "a_s_n", "A"};
  for (int k = 0; k < 6; ++k) {
    M m = base;
    m.*members[k] *= 1.1;
    const auto [soc, v] = run(m);
    EXPECT_GT(std::abs(v - v0), 1e-5) << names[k] << " +10 % does not move the voltage";
    // Members that scale the cathode's lithium store change the SOC rate as 1/x.
    if (k == 0 || k == 3 || k == 5) EXPECT_NEAR((1 - soc) / (1 - soc0), 1 / 1.1, 1e-9) << names[k];
    else EXPECT_NEAR(soc, soc0, 1e-12) << names[k];
  }
}

// ---------------------------------------------------------------- component
TEST(SpmCell, ComponentMatchesTheModelStructAndStopsAtTheCutOff) {
  auto model = build_spm_discharge(1.0, 1.0);
  Assembly a(*model);
  EXPECT_EQ(a.differential_count(), 4);
  Recorder rec(a, {"cell.v", "cell.soc"});
  Simulation sim(a, options(4500.0, 60.0, 1e-9, 1e-11));
  sim.add_observer(&rec);
  sim.run();
  EXPECT_NE(sim.stop_reason().find("v_min"), std::string::npos) << sim.stop_reason();
  EXPECT_NEAR(rec.column("cell.v").back(), 2.8, 1e-6);
  const auto m = SingleParticleModel<4>::from(battery::smith_cell(), 1.0);
  auto x = m.uniform_state(1.0);
  const auto v = rec.column("cell.v");
  double t_prev = 0, worst = 0;
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    integrate(m, x, 6.0, rec.times()[k] - t_prev, 1.0);
    t_prev = rec.times()[k];
    worst = std::max(worst, std::abs(voltage(m, x, 6.0) - v[k]));
  }
  EXPECT_LT(worst, 1e-5);
  // Capacity to 2.8 V at 1C: the P2D delivers 6.32 Ah (battery_test.cpp).
  EXPECT_NEAR(6.0 * sim.time() / 3600, 6.32, 0.05);
  std::cout << "SpmCell 1C: cut-off at " << sim.time() << " s (" << 6.0 * sim.time() / 3600 << " Ah), worst |dV| vs RK4 "
            << worst * 1e6 << " uV\n";
}

}  // namespace
}  // namespace fchps

namespace fchps {
namespace {

// As the generic catalog test: AD Jacobian of the isolated component against
// finite differences at sampled states.
TEST(SpmCell, IsolatedADJacobianMatchesFiniteDifferences) {
  battery::SpmCell<4> cell("spm");
  Assembly a = Assembly::isolated(cell);
  const int n = a.size();
  std::vector<double> y(n), yp(n, 0.01), ca(n, 1.0), cb(n, 3.0);
  std::vector<double> ad(a.pattern().nnz()), fd(a.pattern().nnz());
  for (int trial = 0; trial < 3; ++trial) {
    for (int j = 0; j < n; ++j) y[j] = a.unknowns()[j].nominal * (0.6 + 0.3 * trial + 0.01 * j);
    a.jacobian(0.0, y.data(), yp.data(), ca.data(), cb.data(), ad.data());
    a.jacobian_fd(0.0, y.data(), yp.data(), ca.data(), cb.data(), fd.data(), /*central=*/true);
    for (int64_t k = 0; k < a.pattern().nnz(); ++k)
      EXPECT_NEAR(ad[k], fd[k], 1e-6 * std::max(1.0, std::abs(ad[k]))) << "trial " << trial << ", entry " << k;
  }
}

}  // namespace
}  // namespace fchps
