// The matched radial grid of radial_grid.hpp: a least-squares fit of the
// sphere's surface response by n - 1 poles, then Lanczos to a ladder.
#include "fchps/components/battery/radial_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>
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

// The exact surface-to-mean difference Delta(t) (radial_grid.hpp). For
// t >= 0.01 the eigen-series, with the roots up to lambda^2 t = 60 (the rest
// contribute < e^-60): about 25 of them. Below, the series converges slowly
// (t = 1e-9 would need 10^5 roots), and the Laplace transform gives a closed
// form instead: the surface drop is (1/s) / (sqrt(s) coth(sqrt(s)) - 1), and
// with coth = 1 up to terms of order exp(-2 sqrt(s)) (exp(-1/t) in time,
// e^-100 at t = 0.01) it inverts to sum_k t^(k/2) / Gamma(1 + k/2) =
// e^t (1 + erf(sqrt t)) - 1; Delta is that minus the mean's 3 t.
constexpr double kSeriesFrom = 0.01;
const std::vector<double>& tan_roots() {
  static const std::vector<double> roots = [] {
    std::vector<double> r;
    while (r.empty() || r.back() * r.back() * kSeriesFrom < 60.0) r.push_back(tan_root(static_cast<int>(r.size()) + 1));
    return r;
  }();
  return roots;
}

double surface_to_mean(double t) {
  if (t <= 0) return 0.0;
  if (t < kSeriesFrom) return std::expm1(t) + std::exp(t) * std::erf(std::sqrt(t)) - 3.0 * t;
  const std::vector<double>& roots = tan_roots();
  double s = 0.0;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) {  // small terms first
    const double l2 = *it * *it;
    s += std::exp(-l2 * t) / l2;
  }
  return 0.2 - 2.0 * s;
}

// The step response tables of RadialGrid (step_delta, step_error).
void tabulate_step_response(RadialGrid& g) {
  constexpr int count = 120;
  std::vector<double> t(count);
  for (int i = 0; i < count; ++i) t[i] = 1e-9 * std::pow(kWindowEnd / 1e-9, double(i) / (count - 1));
  g.step_delta = grid_surface_to_mean(g, t);
  g.step_error.resize(count);
  for (int i = 0; i < count; ++i) {
    g.step_error[i] = std::abs(g.step_delta[i] - surface_to_mean(t[i]));
    if (i > 0) g.step_delta[i] = std::max(g.step_delta[i], g.step_delta[i - 1]);
  }
}

RadialGrid finite_volume_grid(int n, RadialSpacing spacing, double stretch) {
  if (!(stretch >= 1.0)) throw ModelError("radial grid: stretch must be >= 1, got " + std::to_string(stretch));
  RadialGrid g;
  g.r.assign(n, 0.0);
  // Interval widths from the centre outward.
  std::vector<double> h(n - 1, 1.0);
  if (spacing == RadialSpacing::Geometric && n > 2) {
    const double q = std::pow(stretch, 1.0 / (n - 2));
    for (int k = 0; k < n - 1; ++k) h[k] = std::pow(q, n - 2 - k);  // centre: stretch, surface: 1
  }
  double total = 0.0;
  for (double x : h) total += x;
  for (int k = 1; k < n; ++k) g.r[k] = g.r[k - 1] + h[k - 1] / total;
  g.r[n - 1] = 1.0;
  g.face.assign(n + 1, 0.0);
  for (int k = 1; k < n; ++k) g.face[k] = 0.5 * (g.r[k - 1] + g.r[k]);
  g.face[n] = 1.0;
  g.weight.assign(n, 0.0);
  g.conductance.assign(n, 0.0);
  for (int k = 0; k < n; ++k) g.weight[k] = std::pow(g.face[k + 1], 3) - std::pow(g.face[k], 3);
  for (int k = 1; k < n; ++k) g.conductance[k] = g.face[k] * g.face[k] / (g.r[k] - g.r[k - 1]);
  return g;
}

}  // namespace

RadialGrid radial_grid(int n, RadialSpacing spacing, double stretch, double t_min) {
  if (n < 2) throw ModelError("radial grid: a particle needs >= 2 radial nodes, got " + std::to_string(n));
  // A pure function of its arguments that costs about half a millisecond
  // (the matched fit, the step response's eigen-decomposition): a pack, a
  // series string or a study builds the same grid for every cell and every
  // run, so each process computes it once per mesh. Bounded: a sweep over
  // many meshes starts the cache afresh instead of growing it.
  using Key = std::tuple<int, RadialSpacing, double, double>;
  static std::mutex mutex;
  static std::map<Key, RadialGrid> computed;
  const Key key{n, spacing, stretch, t_min};  // all four: a bad argument still meets its check
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = computed.find(key); it != computed.end()) return it->second;
  }
  RadialGrid g = spacing == RadialSpacing::Matched ? matched_radial_grid(n, t_min)
                                                   : finite_volume_grid(n, spacing, stretch);
  tabulate_step_response(g);
  const std::lock_guard<std::mutex> lock(mutex);
  if (computed.size() >= 32) computed.clear();
  computed.emplace(key, g);
  return g;
}

const char* spacing_name(RadialSpacing spacing) {
  switch (spacing) {
    case RadialSpacing::Uniform: return "uniform";
    case RadialSpacing::Geometric: return "geometric";
    case RadialSpacing::Matched: return "matched";
  }
  return "?";
}

double RadialGrid::surface_error(double delta) const {
  if (step_delta.empty() || !(delta > 0)) return 0.0;
  if (delta >= step_delta.back()) return step_error.back();
  const auto it = std::lower_bound(step_delta.begin(), step_delta.end(), delta);
  const std::size_t i = static_cast<std::size_t>(it - step_delta.begin());
  if (i == 0) return step_error.front() * delta / step_delta.front();
  const double d0 = step_delta[i - 1], d1 = step_delta[i];
  const double w = d1 > d0 ? (delta - d0) / (d1 - d0) : 1.0;
  return step_error[i - 1] + w * (step_error[i] - step_error[i - 1]);
}

std::vector<double> grid_surface_to_mean(const RadialGrid& g, const std::vector<double>& t) {
  const int n = g.size();
  // w_k / 3 dc_k/dt = g_{k+1} (c_{k+1} - c_k) - g_k (c_k - c_{k-1}) - [k = n-1] 1,
  // symmetrised by s = sqrt(w / 3): M = S^-1 L S^-1.
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) {
    const double c = g.conductance[k];
    L(k, k) += c, L(k - 1, k - 1) += c, L(k, k - 1) -= c, L(k - 1, k) -= c;
  }
  Eigen::VectorXd s(n);
  for (int k = 0; k < n; ++k) s[k] = std::sqrt(g.weight[k] / 3.0);
  const Eigen::MatrixXd M = s.cwiseInverse().asDiagonal() * L * s.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  b[n - 1] = -1.0 / s[n - 1];
  const Eigen::VectorXd beta = eig.eigenvectors().transpose() * b;
  // The zero mode carries the mean (-3 t); the rest is the surface-to-mean difference.
  std::vector<double> out;
  out.reserve(t.size());
  for (double tt : t) {
    double surface_minus_mean = 0.0;
    for (int i = 1; i < n; ++i) {  // eigenvalues ascend: 0 is the mass mode (uniform: mean and surface together)
      const double mu = eig.eigenvalues()[i];
      const double v = eig.eigenvectors()(n - 1, i) / s[n - 1];
      surface_minus_mean += v * beta[i] * (-std::expm1(-mu * tt) / mu);
    }
    out.push_back(-surface_minus_mean);
  }
  return out;
}

double sphere_surface_to_mean(double t) { return surface_to_mean(t); }

RadialGrid matched_radial_grid(int n, double t_min) {
  if (n < 2) throw ModelError("matched radial grid: needs >= 2 nodes, got " + std::to_string(n));
  if (!(t_min > 0 && t_min < 0.1))
    throw ModelError("matched radial grid: t_min must be in (0, 0.1) R^2/D, got " + std::to_string(t_min));
  const int m = n - 1;  // poles besides the mass mode
  Eigen::VectorXd t(kFitTimes), delta(kFitTimes);
  for (int i = 0; i < kFitTimes; ++i) {
    t[i] = t_min * std::pow(kWindowEnd / t_min, double(i) / (kFitTimes - 1));
    delta[i] = surface_to_mean(t[i]);
  }
  // 1. Poles geometric from lambda_1^2 to F / t_min; least-squares weights.
  const double mu_1 = tan_roots()[0] * tan_roots()[0];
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
