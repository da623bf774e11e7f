// The initialisation's damped Newton method with its own KLU (see
// initial_newton.hpp).
#include "fchps/framework/initial_newton.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "fchps/framework/solver.hpp"

namespace fchps {

InitialNewton::InitialNewton(const Assembly& assembly, int klu_ordering)
    : assembly_(assembly), ordering_(klu_ordering == 1 ? 1 : 0) {}

InitialNewton::~InitialNewton() {
  if (numeric_) klu_l_free_numeric(&numeric_, &common_);
  if (symbolic_) klu_l_free_symbolic(&symbolic_, &common_);
}

void InitialNewton::factor(double t, const std::vector<double>& y, const std::vector<double>& yp,
                           const std::vector<char>& unknown_is_y) {
  const int n = assembly_.size();
  seed_y_.resize(n);
  seed_yp_.resize(n);
  values_.resize(assembly_.pattern().nnz());
  for (int j = 0; j < n; ++j) {
    seed_y_[j] = unknown_is_y[j] ? 1.0 : 0.0;
    seed_yp_[j] = unknown_is_y[j] ? 0.0 : 1.0;
  }
  assembly_.jacobian(t, y.data(), yp.data(), seed_y_.data(), seed_yp_.data(), values_.data());
  forget_factors();
  factored_for_ = unknown_is_y;
  // The restarts after events solve for the same unknowns each time: the
  // pivots of the last factorisation for them serve again, refactorised on
  // the new values, unless they met a zero pivot or failed a Newton step.
  if (!pivot_afresh_ && kept_.valid() && kept_for_ == unknown_is_y && kept_.refactor(values_.data())) {
    factors_from_kept_ = true;
    return;
  }
  pivot_afresh_ = false;
  numeric_ = klu_l_factor(colptr_.data(), rowind_.data(), values_.data(), symbolic_, &common_);
  if (numeric_ && common_.status != KLU_SINGULAR &&
      kept_.capture(symbolic_, numeric_, &common_, colptr_.data(), rowind_.data(), values_.data()))
    kept_for_ = unknown_is_y;
  else
    kept_.invalidate();
}

bool InitialNewton::has_factors() const { return factors_from_kept_ || numeric_ != nullptr; }

bool InitialNewton::singular() const {
  return !factors_from_kept_ && (!numeric_ || common_.status == KLU_SINGULAR);
}

void InitialNewton::apply_inverse(std::vector<double>& v) {
  if (factors_from_kept_) kept_.solve(v.data(), v.data());
  else klu_l_solve(symbolic_, numeric_, static_cast<SuiteSparse_long>(v.size()), 1, v.data(), &common_);
}

bool InitialNewton::solve_linear(double t, const std::vector<double>& y, const std::vector<double>& yp,
                                 const std::vector<char>& unknown_is_y, std::vector<double>& rhs) {
  const int n = assembly_.size();
  if (!symbolic_ || static_cast<int>(rhs.size()) != n) return false;
  if (has_factors() && factored_for_ != unknown_is_y) forget_factors();
  if (!has_factors()) {
    factor(t, y, yp, unknown_is_y);
    if (singular()) forget_factors();
    if (!has_factors()) return false;
  }
  apply_inverse(rhs);
  return true;
}

void InitialNewton::forget_factors() {
  if (numeric_) klu_l_free_numeric(&numeric_, &common_);
  factors_from_kept_ = false;  // the kept pivots stay for the next factorisation
}

void InitialNewton::solve(double t, std::vector<double>& y, std::vector<double>& yp,
                          const std::vector<char>& unknown_is_y, double rtol, double atol_scale, const char* purpose,
                          NewtonCounts& counts) {
  const int n = assembly_.size();
  const SparsityPattern& P = assembly_.pattern();
  const auto& u = assembly_.unknowns();
  std::vector<double> r(n), dx(n), simplified(n), y0, yp0;
  if (!symbolic_) {  // first call: analyse once, keep it (the pattern never changes)
    colptr_.assign(P.colptr.begin(), P.colptr.end());
    rowind_.assign(P.rowind.begin(), P.rowind.end());
    klu_l_defaults(&common_);
    common_.ordering = ordering_;
    symbolic_ = klu_l_analyze(n, colptr_.data(), rowind_.data(), &common_);
    if (!symbolic_) throw SolverError(std::string(purpose) + ": KLU analysis failed", t);
  }
  forget_factors();  // this solve's factors: kept after success (solve_linear), freed on failure
  atol_.resize(n);
  for (int j = 0; j < n; ++j) atol_[j] = u[j].abs_tol > 0 ? u[j].abs_tol : atol_scale * u[j].nominal;
  auto norm2 = [&](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return std::sqrt(s);
  };
  weight_.resize(n);
  auto weigh = [&] {  // the weights of the present iterate, once per iterate (a division each)
    for (int j = 0; j < n; ++j) {
      const double ref = unknown_is_y[j] ? y[j] : yp[j];
      weight_[j] = 1.0 / (std::max(rtol, 1e-10) * std::abs(ref) + atol_[j]);
    }
  };
  assembly_.residual(t, y.data(), yp.data(), r.data());
  ++counts.residual_evals;
  double rnorm = norm2(r);
  const int max_iterations = 50;
  bool chord = false;  // the next correction is already in dx, from the kept factors
  for (int iteration = 0;; ++iteration) {
    if (!std::isfinite(rnorm)) {
      forget_factors();
      throw SolverError(std::string(purpose) + ": the residual is not finite at the start values; " +
                            worst_residuals(assembly_, r.data(), 5),
                        t);
    }
    if (rnorm == 0.0) break;
    if (iteration == max_iterations) {
      forget_factors();
      throw SolverError(std::string(purpose) + ": Newton did not converge in " + std::to_string(max_iterations) +
                            " iterations; " + worst_residuals(assembly_, r.data(), 5),
                        t);
    }
    const bool from_kept_factors = chord;
    if (!chord) {  // a fresh Jacobian, factored with partial pivoting
      factor(t, y, yp, unknown_is_y);
      ++counts.jacobians;
      if (singular()) {
        const long col = common_.singular_col;
        std::string which = (col >= 0 && col < n) ? "'" + u[col].name + "'" : "?";
        forget_factors();
        throw SolverError(std::string(purpose) + ": the Jacobian is singular: no pivot for unknown " + which +
                              (unknown_is_y[col >= 0 && col < n ? col : 0] ? "" : " (its derivative)") +
                              "; check that it is determined by the equations and the connections",
                          t);
      }
      dx = r;
      apply_inverse(dx);
    }
    ++counts.iterations;
    // Damped step: halve until the residual norm decreases, or the
    // simplified Newton correction does (Deuflhard's natural monotonicity
    // test, affine invariant: a product row such as P = v i, badly scaled
    // against the rest, must not veto a good step by its quadratic term).
    y0 = y;
    yp0 = yp;
    auto wnorm = [&](const std::vector<double>& v) {  // in the weights last weighed
      double s = 0;
      for (int j = 0; j < n; ++j) s += (v[j] * weight_[j]) * (v[j] * weight_[j]);
      return std::sqrt(s);
    };
    weigh();
    const double dx_norm = wnorm(dx);
    double lambda = 1.0, trial_norm = 0.0;
    bool have_simplified = false, accepted = false;
    for (int halving = 0; halving < 30 && !accepted; ++halving) {
      for (int j = 0; j < n; ++j) (unknown_is_y[j] ? y[j] : yp[j]) = (unknown_is_y[j] ? y0[j] : yp0[j]) - lambda * dx[j];
      assembly_.residual(t, y.data(), yp.data(), r.data());
      ++counts.residual_evals;
      trial_norm = norm2(r);
      have_simplified = false;
      if (std::isfinite(trial_norm)) {
        accepted = trial_norm <= (1.0 - 1e-4 * lambda) * rnorm;
        if (accepted) break;
        simplified = r;
        apply_inverse(simplified);
        have_simplified = true;
        weigh();
        accepted = wnorm(simplified) <= (1.0 - 0.25 * lambda) * dx_norm;
        if (accepted) break;
      }
      lambda *= 0.5;
    }
    if (!accepted) {  // no damped step decreases the residual: stay where it was
      y = y0;
      yp = yp0;
      weigh();
      double full_step = 0.0;
      for (int j = 0; j < n; ++j) full_step = std::max(full_step, std::abs(dx[j]) * weight_[j]);
      if (full_step < 0.1) break;  // at the residual's round-off floor: converged
      assembly_.residual(t, y.data(), yp.data(), r.data());
      ++counts.residual_evals;
      if (from_kept_factors) {  // the kept factors were too stale: a fresh Jacobian
        chord = false;
        continue;
      }
      if (factors_from_kept_) {  // a fresh Jacobian on another solve's pivots: pivot afresh
        pivot_afresh_ = true;
        chord = false;
        continue;
      }
      forget_factors();
      throw SolverError(std::string(purpose) + ": no damped Newton step decreases the residual; " +
                            worst_residuals(assembly_, r.data(), 5),
                        t);
    }
    // A full step that contracted fast goes on with the same factors (the
    // simplified Newton correction is the next step): a re-initialisation
    // after an event starts close, and a Jacobian with its factorisation
    // costs ten solves.
    chord = false;
    if (!have_simplified) weigh();  // else weighed at this iterate already
    if (lambda == 1.0) {
      if (!have_simplified) {
        simplified = r;
        apply_inverse(simplified);
      }
      chord = wnorm(simplified) <= 0.25 * dx_norm;
    }
    double step = 0.0;
    for (int j = 0; j < n; ++j) step = std::max(step, std::abs(lambda * dx[j]) * weight_[j]);
    // Steps in units of the tolerances. At the residual's round-off floor
    // the steps stop shrinking (tight tolerances: rtol 1e-8 with atol 1e-10
    // alternated a 2e-3 step for 50 iterations): a stalled residual with a
    // step below a tenth of the tolerance is converged (IDA's own Newton
    // stops at a third).
    const bool stalled = trial_norm >= 0.5 * rnorm;
    rnorm = trial_norm;
    if (step < 1e-6 || (stalled && step < 0.1)) break;
    if (chord) dx = simplified;
  }
}

std::string worst_residuals(const Assembly& assembly, const double* r, int count) {
  std::vector<int> order(assembly.equation_count());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int i) { return std::isfinite(r[i]) ? std::abs(r[i]) : std::numeric_limits<double>::infinity(); };
  std::partial_sort(order.begin(), order.begin() + std::min<int>(count, order.size()), order.end(),
                    [&](int p, int q) { return key(p) > key(q); });
  std::ostringstream s;
  s << "largest residuals:";
  for (int k = 0; k < std::min<int>(count, order.size()); ++k)
    s << (k ? ";" : "") << " '" << assembly.equation_names()[order[k]] << "' = " << r[order[k]];
  return s.str();
}

}  // namespace fchps
