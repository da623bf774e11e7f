// Extended Kalman filter: equal to the textbook linear Kalman filter on a
// linear model, AD Jacobians against finite differences, Van Loan noise
// against closed forms, statistical consistency (NEES) on a nonlinear model,
// and input validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "fchps/components/control/ekf.hpp"

namespace fchps::control {
namespace {

// Damped oscillator: x1' = x2, x2' = -w^2 x1 - 2 zeta w x2 + b u, y = x1.
struct Oscillator {
  static constexpr int nx = 2, nu = 1, ny = 1;
  double w = 2.0, zeta = 0.1, b = 1.0;
  template <class T> void f(const T* x, const double* u, T* dxdt) const {
    dxdt[0] = x[1];
    dxdt[1] = -w * w * x[0] - 2.0 * zeta * w * x[1] + b * u[0];
  }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0]; }
  Eigen::Matrix2d A() const { return (Eigen::Matrix2d() << 0, 1, -w * w, -2 * zeta * w).finished(); }
  Eigen::Vector2d B() const { return {0, b}; }
  Eigen::RowVector2d C() const { return {1, 0}; }
};

// Damped pendulum driven by a torque u, measured through sin(angle).
struct Pendulum {
  static constexpr int nx = 2, nu = 1, ny = 1;
  template <class T> void f(const T* x, const double* u, T* dxdt) const {
    dxdt[0] = x[1];
    dxdt[1] = -sin(x[0]) - 0.1 * x[1] + u[0];
  }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = sin(x[0]); }
};

// A coupled nonlinear model that exercises several elementary functions.
struct Coupled {
  static constexpr int nx = 3, nu = 1, ny = 2;
  template <class T> void f(const T* x, const double* u, T* dxdt) const {
    dxdt[0] = x[1] + 0.3 * tanh(x[0] * x[2]);
    dxdt[1] = -sin(x[0]) - 0.2 * x[1] + x[2] * u[0];
    dxdt[2] = -0.5 * x[2] + 0.1 * exp(-x[0] * x[0]) * cos(x[1]);
  }
  template <class T> void h(const T* x, const double* u, T* y) const {
    y[0] = sin(x[0]) * x[2];
    y[1] = x[1] * x[1] + u[0] * exp(0.2 * x[2]);
  }
};

// Scalar dx/dt = a x without input (also checks that nu = 0 works).
struct Scalar {
  static constexpr int nx = 1, nu = 0, ny = 1;
  double a;
  template <class T> void f(const T* x, const double*, T* dxdt) const { dxdt[0] = a * x[0]; }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0]; }
};

template <class M>
using Ekf = ExtendedKalmanFilter<M>;
using Noise = Ekf<Oscillator>::NoiseDiscretization;

// Draw from N(0, Q) for Q symmetric PSD (possibly singular): Q = V D V^T.
template <int n>
Eigen::Matrix<double, n, 1> gaussian(const Eigen::Matrix<double, n, n>& Q, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, n, n>> eig(Q);
  Eigen::Matrix<double, n, 1> z;
  for (int i = 0; i < n; ++i) z[i] = std::sqrt(std::max(eig.eigenvalues()[i], 0.0)) * normal(rng);
  return eig.eigenvectors() * z;
}

// Van Loan (1978), written out in the test: E = expm([[-A, Qc], [0, A^T]] Ts),
// Phi = (lower-right block of E)^T, Qd = Phi (upper-right block of E).
Eigen::Matrix2d van_loan(const Eigen::Matrix2d& A, const Eigen::Matrix2d& Qc, double Ts) {
  Eigen::Matrix4d M;
  M << -A, Qc, Eigen::Matrix2d::Zero(), A.transpose();
  const Eigen::Matrix4d E = (M * Ts).exp();
  return E.bottomRightCorner<2, 2>().transpose() * E.topRightCorner<2, 2>();
}

TEST(ExtendedKalmanFilter, EqualsLinearKalmanFilterOnLinearModel) {
  const Oscillator model;
  const double Ts = 0.05;
  const int substeps = 4;
  const Eigen::Matrix2d A = model.A();
  const Eigen::Vector2d B = model.B();
  const Eigen::RowVector2d C = model.C();

  // The RK4 map of the affine system, written independently of the filter:
  // RK4 applied to the identity of z = [x; u], z' = [[A, B], [0, 0]] z.
  Eigen::Matrix3d Aaug = Eigen::Matrix3d::Zero();
  Aaug.topLeftCorner<2, 2>() = A;
  Aaug.topRightCorner<2, 1>() = B;
  Eigen::Matrix3d Z = Eigen::Matrix3d::Identity();
  const double dt = Ts / substeps;
  for (int s = 0; s < substeps; ++s) {
    const Eigen::Matrix3d K1 = Aaug * Z;
    const Eigen::Matrix3d K2 = Aaug * (Z + 0.5 * dt * K1);
    const Eigen::Matrix3d K3 = Aaug * (Z + 0.5 * dt * K2);
    const Eigen::Matrix3d K4 = Aaug * (Z + dt * K3);
    Z += dt / 6 * (K1 + 2 * K2 + 2 * K3 + K4);
  }
  const Eigen::Matrix2d Phi = Z.topLeftCorner<2, 2>();
  const Eigen::Vector2d Gamma = Z.topRightCorner<2, 1>();

  const Eigen::Matrix2d Qc = (Eigen::Matrix2d() << 0.02, 0.005, 0.005, 0.1).finished();
  const double R = 0.04;
  const Eigen::Vector2d x0(1.0, -0.5);
  const Eigen::Matrix2d P0 = Eigen::Vector2d(0.3, 0.2).asDiagonal();

  for (const Noise noise : {Noise::VanLoan, Noise::FirstOrder}) {
    SCOPED_TRACE(noise == Noise::VanLoan ? "VanLoan" : "FirstOrder");
    const Eigen::Matrix2d Qd = noise == Noise::VanLoan ? van_loan(A, Qc, Ts) : Eigen::Matrix2d(Qc * Ts);
    Ekf<Oscillator> ekf(model, {.sample_time = Ts, .substeps = substeps, .noise = noise}, x0, P0, Qc,
                        Ekf<Oscillator>::My::Constant(R));

    std::mt19937_64 rng(20240611);
    std::normal_distribution<double> normal;
    Eigen::Vector2d truth = x0 + gaussian<2>(P0, rng);
    Eigen::Vector2d x = x0;  // textbook Kalman filter
    Eigen::Matrix2d P = P0;
    double x_error = 0, P_error = 0;
    for (int k = 0; k < 200; ++k) {
      const double u = std::sin(0.3 * k);
      truth = Phi * truth + Gamma * u + gaussian<2>(Qd, rng);
      const double y = C * truth + std::sqrt(R) * normal(rng);

      x = Phi * x + Gamma * u;
      P = Phi * P * Phi.transpose() + Qd;
      const double S = C * P * C.transpose() + R;
      const Eigen::Vector2d K = P * C.transpose() / S;
      x += K * (y - C * x);
      P = (Eigen::Matrix2d::Identity() - K * C) * P;

      const Eigen::Matrix<double, 1, 1> uv(u), yv(y);
      ekf.predict(uv);
      ekf.update(uv, yv);
      // Relative to the scale the estimate is meaningful at (x itself may pass near 0).
      const double x_scale = std::max(x.norm(), std::sqrt(P.trace()));
      x_error = std::max(x_error, (ekf.state() - x).norm() / x_scale);
      P_error = std::max(P_error, (ekf.covariance() - P).norm() / P.norm());
    }
    EXPECT_LE(x_error, 1e-10);
    EXPECT_LE(P_error, 1e-10);
    // Not vacuous: the filter has converged away from P0 and tracks the truth.
    EXPECT_LT(ekf.covariance()(0, 0), 0.5 * P0(0, 0));
    EXPECT_LT((ekf.state() - truth).norm(), 5 * std::sqrt(ekf.covariance().trace()));
  }
}

TEST(ExtendedKalmanFilter, JacobiansMatchCentralDifferences) {
  using F = Ekf<Coupled>;
  const Coupled model;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-1.5, 1.5);
  for (const int substeps : {1, 7}) {
    const F ekf(model, {.sample_time = 0.3, .substeps = substeps}, F::Vx::Zero(), F::Mx::Identity(),
                F::Mx::Identity(), F::My::Identity());
    for (int trial = 0; trial < 5; ++trial) {
      F::Vx x;
      for (int i = 0; i < 3; ++i) x[i] = uniform(rng);
      const F::Vu u(uniform(rng));

      // The value is plain RK4 on double (independent of the Dual path).
      F::Vx xr = x;
      const double dt = 0.3 / substeps;
      auto rhs = [&](const F::Vx& z) {
        F::Vx r;
        model.f(z.data(), u.data(), r.data());
        return r;
      };
      for (int s = 0; s < substeps; ++s) {
        const F::Vx k1 = rhs(xr), k2 = rhs(xr + 0.5 * dt * k1), k3 = rhs(xr + 0.5 * dt * k2), k4 = rhs(xr + dt * k3);
        xr += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
      const auto [next, Fx] = ekf.discrete_step(x, u);
      EXPECT_LE((next - xr).cwiseAbs().maxCoeff(), 1e-14);

      F::Myx H;
      const F::Vy y = ekf.measurement(x, u, &H);
      F::Vy y_double;
      model.h(x.data(), u.data(), y_double.data());
      EXPECT_LE((y - y_double).cwiseAbs().maxCoeff(), 1e-15);

      F::Mx Ffd;
      F::Myx Hfd;
      for (int j = 0; j < 3; ++j) {
        const double step = 1e-5 * std::max(1.0, std::abs(x[j]));
        F::Vx xp = x, xm = x;
        xp[j] += step;
        xm[j] -= step;
        Ffd.col(j) = (ekf.discrete_step(xp, u).first - ekf.discrete_step(xm, u).first) / (2 * step);
        Hfd.col(j) = (ekf.measurement(xp, u) - ekf.measurement(xm, u)) / (2 * step);
      }
      EXPECT_LE((Fx - Ffd).cwiseAbs().maxCoeff(), 1e-7) << "F at trial " << trial;
      EXPECT_LE((H - Hfd).cwiseAbs().maxCoeff(), 1e-7) << "H at trial " << trial;
      EXPECT_GT((Fx - F::Mx::Identity()).norm(), 0.1);  // the map is far from trivial
    }
  }
}

TEST(ExtendedKalmanFilter, VanLoanMatchesClosedForms) {
  using F = Ekf<Scalar>;
  const double q = 0.5;
  for (const double a : {-2.0, -0.7, 0.3, 1.5}) {
    for (const double Ts : {0.1, 1.0}) {
      F ekf(Scalar{a}, {.sample_time = Ts}, F::Vx(1.0), F::Mx::Zero(), F::Mx(q), F::My(1.0));
      // Qd = int_0^Ts e^(2 a s) q ds.
      const double exact = q * (std::exp(2 * a * Ts) - 1) / (2 * a);
      const double Qd = ekf.process_noise(F::Vx(1.0), F::Vu())(0, 0);
      EXPECT_NEAR(Qd, exact, 1e-13 * exact) << "a = " << a << ", Ts = " << Ts;
      // predict() adds this Qd: from P = 0 the prior covariance is Qd itself.
      ekf.predict(F::Vu());
      EXPECT_NEAR(ekf.covariance()(0, 0), exact, 1e-13 * exact);

      const F first(Scalar{a}, {.sample_time = Ts, .noise = F::NoiseDiscretization::FirstOrder}, F::Vx(1.0),
                    F::Mx::Zero(), F::Mx(q), F::My(1.0));
      EXPECT_DOUBLE_EQ(first.process_noise(F::Vx(1.0), F::Vu())(0, 0), q * Ts);
    }
  }

  // Matrix case with non-normal A and singular Qc: Qd(Ts) = int_0^Ts e^(As) Qc e^(A^T s) ds
  // satisfies A Qd + Qd A^T = Phi Qc Phi^T - Qc (integrate d/ds of the integrand).
  const Oscillator model{.w = 3.0, .zeta = 0.05};
  const Eigen::Matrix2d Qc = Eigen::Vector2d(0.0, 0.7).asDiagonal();
  const double Ts = 0.4;
  const Ekf<Oscillator> ekf(model, {.sample_time = Ts}, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity(), Qc,
                            Ekf<Oscillator>::My(1.0));
  const Eigen::Matrix2d Qd = ekf.process_noise(Eigen::Vector2d(0.3, -1.0), Ekf<Oscillator>::Vu(2.0));
  const Eigen::Matrix2d A = model.A();
  const Eigen::Matrix2d Phi = (A * Ts).exp();
  const Eigen::Matrix2d lhs = A * Qd + Qd * A.transpose(), rhs = Phi * Qc * Phi.transpose() - Qc;
  EXPECT_LE((lhs - rhs).norm(), 1e-12 * Qc.norm());
  EXPECT_GT(Qd.determinant(), 0.0);  // noise on x2 alone still spreads to x1
}

// process_noise keeps the last Qd for the A it was computed at: a nonlinear
// model's Qd must follow its state (no stale value), a linear one's is the
// same at every state, and either equals a fresh filter's to the bit.
TEST(ExtendedKalmanFilter, VanLoanNoiseFollowsTheLinearisation) {
  using F = Ekf<Pendulum>;
  const Eigen::Matrix2d Qc = Eigen::Vector2d(0.0, 0.4).asDiagonal();
  auto fresh = [&] { return F(Pendulum{}, {.sample_time = 0.5}, F::Vx::Zero(), F::Mx::Identity(), Qc, F::My(1.0)); };
  const F kept = fresh();
  const F::Vu u(0.2);
  const F::Mx at_rest = kept.process_noise(F::Vx(0.0, 0.0), u);
  const F::Mx tilted = kept.process_noise(F::Vx(1.2, 0.3), u);  // A depends on cos(angle)
  EXPECT_GT((at_rest - tilted).norm(), 1e-3 * at_rest.norm());
  EXPECT_EQ(tilted, fresh().process_noise(F::Vx(1.2, 0.3), u));
  EXPECT_EQ(kept.process_noise(F::Vx(0.0, 0.0), u), at_rest);
  // The pendulum's A does not see the angular rate: the same A, the same Qd.
  EXPECT_EQ(kept.process_noise(F::Vx(0.0, 5.0), u), at_rest);

  using G = Ekf<Oscillator>;
  const G linear(Oscillator{}, {.sample_time = 0.5}, G::Vx::Zero(), G::Mx::Identity(), Qc, G::My(1.0));
  const G::Mx Qd = linear.process_noise(G::Vx(0.0, 0.0), G::Vu(0.0));
  EXPECT_EQ(linear.process_noise(G::Vx(3.0, -2.0), G::Vu(1.0)), Qd);
  const G other(Oscillator{}, {.sample_time = 0.5}, G::Vx::Zero(), G::Mx::Identity(), Qc, G::My(1.0));
  EXPECT_EQ(other.process_noise(G::Vx(3.0, -2.0), G::Vu(1.0)), Qd);
}

// Chi-square quantile by the Wilson-Hilferty approximation
//   chi2_p(k) ~= k (1 - 2/(9k) + z_p sqrt(2/(9k)))^3,
// relative error ~1e-3 at k = 100 (exact 95 % bounds: 74.222, 129.561).
double chi_square_quantile(double k, double z) {
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3);
}

struct NeesStats {
  double inside_fraction;  // of time steps whose run-averaged NEES is in the 95 % band
  double grand_mean;
};

// Monte Carlo on the pendulum. The truth follows the filter's own discrete
// model, x_(k+1) = phi(x_k, u_k) + w_k with w_k ~ N(0, Qd(x_k, u_k)), and
// y_k = h(x_k) + v_k with v_k ~ N(0, R). The filter is told the noise levels
// times `believed`, so believed != 1 is a mis-tuned filter.
NeesStats pendulum_nees(double believed) {
  using F = Ekf<Pendulum>;
  constexpr int runs = 50, steps = 200;
  const double Ts = 0.1;
  const F::Vx x0(0.6, 0.0);
  const F::Mx P0 = F::Vx(0.1 * 0.1, 0.1 * 0.1).asDiagonal();
  const F::Mx Qc = F::Vx(1e-4, 4e-3).asDiagonal();
  const double R = 0.05 * 0.05;

  std::vector<double> nees(steps, 0.0);
  for (int run = 0; run < runs; ++run) {
    std::mt19937_64 rng(1000 + run);
    std::normal_distribution<double> normal;
    F ekf(Pendulum{}, {.sample_time = Ts}, x0, believed * P0, believed * Qc, F::My(believed * R));
    F::Vx truth = x0 + gaussian<2>(P0, rng);
    for (int k = 0; k < steps; ++k) {
      const F::Vu u(0.3 * std::sin(0.5 * k * Ts));
      truth = ekf.discrete_step(truth, u).first + gaussian<2>(ekf.process_noise(truth, u) / believed, rng);
      const F::Vy y = ekf.measurement(truth, u) + F::Vy(std::sqrt(R) * normal(rng));
      ekf.predict(u);
      ekf.update(u, y);
      const F::Vx e = truth - ekf.state();
      nees[k] += e.dot(ekf.covariance().llt().solve(e)) / runs;
    }
  }
  // runs * (mean NEES) ~ chi2(runs * nx) for a consistent filter.
  const double dof = runs * Pendulum::nx, z975 = 1.959963984540054;  // standard normal 97.5 % quantile
  const double lo = chi_square_quantile(dof, -z975) / runs, hi = chi_square_quantile(dof, z975) / runs;
  int inside = 0;
  double sum = 0;
  for (const double v : nees) {
    inside += (v >= lo && v <= hi);
    sum += v;
  }
  return {double(inside) / steps, sum / steps};
}

TEST(ExtendedKalmanFilter, ChiSquareQuantileApproximation) {
  // Exact quantiles, scipy.stats.chi2.ppf([0.025, 0.975], 100) = 74.2219, 129.5612
  // (also obtained by bisection on the regularised lower incomplete gamma function).
  EXPECT_NEAR(chi_square_quantile(100, -1.959963984540054), 74.2219, 0.05);
  EXPECT_NEAR(chi_square_quantile(100, 1.959963984540054), 129.5612, 0.05);
}

TEST(ExtendedKalmanFilter, ConsistentOnNonlinearPendulum) {
  const NeesStats s = pendulum_nees(1.0);
  EXPECT_GE(s.inside_fraction, 0.85);
  EXPECT_GE(s.grand_mean, 0.8 * Pendulum::nx);
  EXPECT_LE(s.grand_mean, 1.2 * Pendulum::nx);
  // The same check has the power to reject a filter that is overconfident by 2x in variance.
  const NeesStats over = pendulum_nees(0.5);
  EXPECT_GT(over.grand_mean, 1.2 * Pendulum::nx);
  EXPECT_LT(over.inside_fraction, 0.85);
}

// Expect std::invalid_argument whose message names `argument`.
template <class Body>
void expect_invalid(Body body, const std::string& argument) {
  try {
    body();
    ADD_FAILURE() << "no exception for " << argument;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(": " + argument + " "), std::string::npos) << e.what();
  }
}

TEST(ExtendedKalmanFilter, RejectsInvalidInputs) {
  using F = Ekf<Oscillator>;
  const F::Vx x0 = F::Vx::Zero();
  const F::Mx I = F::Mx::Identity();
  const F::My R(1.0);
  const double nan = std::nan("");
  auto make = [&](F::Options o, F::Vx x, F::Mx P, F::Mx Q, F::My Rd) { return F(Oscillator{}, o, x, P, Q, Rd); };

  expect_invalid([&] { make({.sample_time = 0.0}, x0, I, I, R); }, "options.sample_time");
  expect_invalid([&] { make({.sample_time = -0.1}, x0, I, I, R); }, "options.sample_time");
  expect_invalid([&] { make({.sample_time = nan}, x0, I, I, R); }, "options.sample_time");
  expect_invalid([&] { make({.sample_time = 0.1, .substeps = 0}, x0, I, I, R); }, "options.substeps");
  expect_invalid([&] { make({.sample_time = 0.1}, F::Vx(nan, 0), I, I, R); }, "x0");
  const F::Mx asymmetric = (F::Mx() << 1, 0.5, 0, 1).finished();
  const F::Mx indefinite = (F::Mx() << 1, 2, 2, 1).finished();  // eigenvalues 3, -1
  expect_invalid([&] { make({.sample_time = 0.1}, x0, asymmetric, I, R); }, "P0");
  expect_invalid([&] { make({.sample_time = 0.1}, x0, indefinite, I, R); }, "P0");
  expect_invalid([&] { make({.sample_time = 0.1}, x0, I, -I, R); }, "Qc");
  expect_invalid([&] { make({.sample_time = 0.1}, x0, I, I * nan, R); }, "Qc");
  expect_invalid([&] { make({.sample_time = 0.1}, x0, I, I, F::My(0.0)); }, "Rd");
  expect_invalid([&] { make({.sample_time = 0.1}, x0, I, I, F::My(-1.0)); }, "Rd");
  // Positive semi-definite (zero) P0 and Qc are legitimate.
  EXPECT_NO_THROW(make({.sample_time = 0.1}, x0, F::Mx::Zero(), F::Mx::Zero(), R));

  F ekf = make({.sample_time = 0.1}, x0, I, I, R);
  expect_invalid([&] { ekf.predict(F::Vu(nan)); }, "u");
  expect_invalid([&] { ekf.update(F::Vu(0.0), F::Vy(nan)); }, "y");
  EXPECT_EQ(ekf.state(), x0);  // rejected calls leave the filter untouched
  EXPECT_EQ(ekf.covariance(), I);
  // An estimate restored from elsewhere is checked; the filter's own handed
  // back (a block's every sample) is taken as it is.
  expect_invalid([&] { ekf.set_estimate(x0, indefinite); }, "P must be");
  expect_invalid([&] { ekf.set_estimate(F::Vx(nan, 0), I); }, "x must be");
  ekf.predict(F::Vu(0.5));
  ekf.update(F::Vu(0.5), F::Vy(0.2));
  const F::Vx x = ekf.state();
  const F::Mx P = ekf.covariance();
  ekf.set_estimate(x, P);
  EXPECT_EQ(ekf.state(), x);
  EXPECT_EQ(ekf.covariance(), P);
  EXPECT_EQ(P, P.transpose());
}

}  // namespace
}  // namespace fchps::control

namespace fchps::control {
namespace {

// The oscillator with its parameters as a scalar type P: with P = Dual<2>,
// the filter carries d/dw and d/dzeta through the gain, the Joseph update
// and the Van Loan noise (whose A depends on both).
template <class P>
struct ParametricOscillator {
  static constexpr int nx = 2, nu = 1, ny = 1;
  P w, zeta;
  template <class T> void f(const T* x, const double* u, T* dxdt) const {
    dxdt[0] = x[1];
    dxdt[1] = -w * w * x[0] - 2.0 * zeta * w * x[1] + u[0];
  }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0] + 0.1 * x[0] * x[0]; }
};

// Runs the filter over fixed measurements; returns the final estimate.
template <class P>
Eigen::Matrix<P, 2, 1> filter_run(const ParametricOscillator<P>& model, const std::vector<double>& u,
                                  const std::vector<double>& y) {
  using F = ExtendedKalmanFilter<ParametricOscillator<P>, P>;
  const typename F::Mx P0 = F::Mx::Identity() * P(0.5), Qc = F::Mx::Identity() * P(0.01);
  const typename F::My R = F::My::Constant(P(0.04));
  F ekf(model, {.sample_time = 0.2, .substeps = 4}, F::Vx::Constant(P(0.3)), P0, Qc, R);
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (k > 0) ekf.predict(typename F::Vu(u[k - 1]));
    ekf.update(typename F::Vu(u[k]), typename F::Measurement(y[k]));
  }
  return ekf.state();
}

TEST(ExtendedKalmanFilter, ParameterSensitivityMatchesCentralDifferences) {
  // Measurements of a "true" oscillator the filter's parameters do not match.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::vector<double> u, y;
  double x0 = 1.0, x1 = 0.0;
  for (int k = 0; k < 60; ++k) {
    u.push_back(std::sin(0.3 * k));
    y.push_back(x0 + 0.1 * x0 * x0 + noise(rng));
    for (int s = 0; s < 20; ++s) {  // explicit Euler at 0.01 s: a truth, not the filter's map
      const double a = x1, b = -2.2 * 2.2 * x0 - 2 * 0.15 * 2.2 * x1 + u.back();
      x0 += 0.01 * a;
      x1 += 0.01 * b;
    }
  }
  const double w = 2.0, zeta = 0.1;
  using D = Dual<2>;
  ParametricOscillator<D> seeded{D(w), D(zeta)};
  seeded.w.d[0] = 1.0;
  seeded.zeta.d[1] = 1.0;
  const auto dual = filter_run(seeded, u, y);
  const auto nominal = filter_run(ParametricOscillator<double>{w, zeta}, u, y);
  for (int lane = 0; lane < 2; ++lane) {
    const double h = 1e-6;
    const auto plus = filter_run(ParametricOscillator<double>{w + (lane == 0 ? h : 0), zeta + (lane == 1 ? h : 0)}, u, y);
    const auto minus = filter_run(ParametricOscillator<double>{w - (lane == 0 ? h : 0), zeta - (lane == 1 ? h : 0)}, u, y);
    for (int i = 0; i < 2; ++i) {
      const double fd = (plus[i] - minus[i]) / (2 * h);
      EXPECT_NEAR(dual[i].d[lane], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "lane " << lane << ", x" << i;
      EXPECT_GT(std::abs(fd), 1e-3) << "lane " << lane << ", x" << i;  // not a vacuous comparison
    }
  }
  // The values are the double filter's, to round-off (Eigen's kernels sum in another order).
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(dual[i].v, nominal[i], 1e-13);
}

}  // namespace
}  // namespace fchps::control
