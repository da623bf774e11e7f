// The matched radial grid of radial_grid.hpp: a least-squares fit of the
// sphere's surface response by n - 1 poles, then Lanczos to a ladder.
#include "components/battery/radial_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

namespace fchps::battery {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kWindowEnd = 3.0;  // R^2/D: every mode has decayed (exp(-20.19 * 3) ~ 1e-26)
constexpr int kFitTimes = 200;

// n-th positive root of tan x = x, in (n pi, n pi + pi/2): bisection on
// sin x - x cos x (which changes sign there), finished by Newton.
double tan_root(int n) {
  auto f = [](double x) { return std::sin(x) - x * std::cos(x); };
  double lo = n * kPi, hi = n * kPi + 0.5 * kPi;
  const double f_lo = f(lo);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if ((f(mid) > 0) == (f_lo > 0)) lo = mid;
    else hi = mid;
  }
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 3; ++it) x -= f(x) / (x * std::sin(x));  // f' = x sin x
  return x;
}

// The roots with lambda^2 t_min up to 60 (the rest contribute < e^-60).
const std::vector<double>& tan_roots(double t_min) {
  static thread_local std::vector<double> roots;
  const double needed = std::sqrt(60.0 / t_min);
  while (roots.empty() || roots.back() < needed) roots.push_back(tan_root(static_cast<int>(roots.size()) + 1));
  return roots;
}

double surface_to_mean(double t, const std::vector<double>& roots) {
  double s = 0.0;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) {  // small terms first
    const double l2 = *it * *it;
    s += std::exp(-l2 * t) / l2;
  }
  return 0.2 - 2.0 * s;
}

}  // namespace

double sphere_surface_to_mean(double t) {
  if (t <= 0) return 0.0;
  return surface_to_mean(t, tan_roots(std::min(t, 1.0)));
}

RadialGrid matched_radial_grid(int n, double t_min) {
  if (n < 2) throw ModelError("matched radial grid: needs >= 2 nodes, got " + std::to_string(n));
  if (!(t_min > 0 && t_min < 0.1))
    throw ModelError("matched radial grid: t_min must be in (0, 0.1) R^2/D, got " + std::to_string(t_min));
  const std::vector<double>& roots = tan_roots(t_min);
  const int m = n - 1;  // poles besides the mass mode
  Eigen::VectorXd t(kFitTimes), delta(kFitTimes);
  for (int i = 0; i < kFitTimes; ++i) {
    t[i] = t_min * std::pow(kWindowEnd / t_min, double(i) / (kFitTimes - 1));
    delta[i] = surface_to_mean(t[i], roots);
  }
  // 1. Poles geometric from lambda_1^2 to F / t_min; least-squares weights.
  const double mu_1 = roots[0] * roots[0];
  double best_error = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_mu, best_w;
  for (int f = 0; f < 25; ++f) {
    const double F = 0.3 * std::pow(100.0, f / 24.0);
    const double mu_top = F / t_min;
    if (mu_top <= mu_1) continue;
    Eigen::VectorXd mu(m);
    for (int k = 0; k < m; ++k) mu[k] = m == 1 ? mu_top : mu_1 * std::pow(mu_top / mu_1, double(k) / (m - 1));
    Eigen::MatrixXd A(kFitTimes, m);
    for (int i = 0; i < kFitTimes; ++i)
      for (int k = 0; k < m; ++k) A(i, k) = -std::expm1(-mu[k] * t[i]) / mu[k] / delta[i];
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(kFitTimes);
    const Eigen::VectorXd w = A.colPivHouseholderQr().solve(ones);
    if ((w.array() <= 0).any()) continue;
    const double error = (A * w - ones).cwiseAbs().maxCoeff();
    if (error < best_error) best_error = error, best_mu = mu, best_w = w;
  }
  if (!std::isfinite(best_error))
    throw ModelError("matched radial grid: no fit with positive weights for n_r = " + std::to_string(n) +
                     " (they exist up to about 21 nodes); use the geometric spacing for finer grids");

  // 2. Lanczos on D = diag(0, mu) from q0 = sqrt(3, w) / norm, fully reorthogonalised.
  Eigen::VectorXd d(n), q0(n);
  d[0] = 0.0;
  q0[0] = std::sqrt(3.0);
  for (int k = 0; k < m; ++k) d[k + 1] = best_mu[k], q0[k + 1] = std::sqrt(best_w[k]);
  q0.normalize();
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(n);
  Q.col(0) = q0;
  for (int k = 0; k + 1 < n; ++k) {
    Eigen::VectorXd v = d.cwiseProduct(Q.col(k));
    for (int pass = 0; pass < 2; ++pass) v -= Q.leftCols(k + 1) * (Q.leftCols(k + 1).transpose() * v);
    beta[k] = v.norm();
    if (!(beta[k] > 0)) throw ModelError("matched radial grid: Lanczos broke down");
    Q.col(k + 1) = v / beta[k];
  }
  // Lanczos index k = 0 is the surface. The zero mode (e_0 in pole
  // coordinates) has components Q(0, k): V_k = Q(0, k)^2 / 3; the
  // off-diagonal beta_k couples k and k + 1: G = beta_k sqrt(V_k V_k+1).
  RadialGrid g;
  g.weight.assign(n, 0.0);
  g.conductance.assign(n, 0.0);
  std::vector<double> V(n);
  for (int k = 0; k < n; ++k) V[k] = Q(0, k) * Q(0, k) / 3.0;
  for (int k = 0; k < n; ++k) {
    const int c = n - 1 - k;  // centre-first index
    g.weight[c] = 3.0 * V[k];
    if (k + 1 < n) g.conductance[c] = beta[k] * std::sqrt(V[k] * V[k + 1]);
  }
  double total = 0.0;
  for (double w : g.weight) total += w;
  for (double& w : g.weight) w /= total;  // exactly 1 up to round-off already
  // Radii for plots: faces enclose the cumulative volumes, nodes f^2 / g apart.
  g.face.assign(n + 1, 0.0);
  double cumulative = 0.0;
  for (int k = 0; k < n; ++k) {
    cumulative += g.weight[k];
    g.face[k + 1] = std::cbrt(cumulative);
  }
  g.face[n] = 1.0;
  g.r.assign(n, 1.0);
  for (int k = n - 1; k > 0; --k) g.r[k - 1] = g.r[k] - g.face[k] * g.face[k] / g.conductance[k];
  g.t_min = t_min;
  g.fit_error = best_error;
  return g;
}

}  // namespace fchps::battery
