// Gain-scheduled LQ state feedback as a signal block:
//   u = sat(u_bar - K (x - x_bar)),  K = R^-1 B^T P,  P from the CARE of (A, B, Q, R),
// with (x_bar, u_bar) the model's equilibrium for the scheduling signals s
// and A, B the model's Jacobians there, from AD. The law is continuous (an
// algebraic equation of the DAE). The gain is re-designed when a scheduling
// signal has moved by more than `threshold` relative to its value at the last
// design (the paper: 1 % of P_load or v_st), detected either
//  * at check instants every Ts (period > 0), or
//  * exactly, by root functions threshold |s_last| - |s - s_last| (period = 0):
//    no periodic stops, so the integrator keeps its long steps between moves.
// With `s_design` given, the first gain is designed for it before the run
// (the operating point the start is sought at) and checked again at t0.
// Re-solves warm-start Newton-Kleinman from the previous P and fall back to
// the Schur method; if both fail the block keeps its previous gain and
// counts the failure (`failed_solves`, last reason in last_failure()).
//
// Model: static constexpr int nx, nu, ns;
//   template <class T> void f(const T* x, const T* u, const double* s, T* dxdt) const;
//   void equilibrium(const double* s, double* x_bar, double* u_bar) const;
#pragma once

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fchps/components/control/care.hpp"
#include "fchps/framework/model.hpp"
#include "fchps/framework/text.hpp"

namespace fchps::control {

template <class Model>
class LQRBlock : public Atomic<LQRBlock<Model>> {
  using Base = Atomic<LQRBlock<Model>>;
  static constexpr int nx = Model::nx, nu = Model::nu, ns = Model::ns;
  using D = Dual<nx + nu>;

 public:
  LQRBlock(std::string name, Model model, Eigen::MatrixXd Q, Eigen::MatrixXd R, double period,
           std::vector<double> u_min, std::vector<double> u_max, double threshold = 0.01,
           std::vector<double> s_design = {})
      : Base(std::move(name)),
        Ts(*this, "Ts", period, "s", "scheduling check period (0: re-design exactly when s has moved)",
           Bounds::non_negative()),
        threshold(*this, "threshold", threshold, "1", "relative change of s that triggers a re-solve", Bounds::positive()),
        model_(std::move(model)),
        Q_(std::move(Q)),
        R_(std::move(R)),
        u_min_(std::move(u_min)),
        u_max_(std::move(u_max)) {
    if (Q_.rows() != nx || Q_.cols() != nx || R_.rows() != nu || R_.cols() != nu)
      throw ModelError("LQR '" + this->name() + "': Q must be " + std::to_string(nx) + "x" + std::to_string(nx) +
                       " and R " + std::to_string(nu) + "x" + std::to_string(nu));
    if (static_cast<int>(u_min_.size()) != nu || static_cast<int>(u_max_.size()) != nu)
      throw ModelError("LQR '" + this->name() + "': give one u_min and one u_max per input");
    if (!s_design.empty() && static_cast<int>(s_design.size()) != ns)
      throw ModelError("LQR '" + this->name() + "': s_design needs " + std::to_string(ns) + " values");
    if (!s_design.empty()) {
      try {
        initial_ = design(s_design.data(), nullptr);
      } catch (const CareError& e) {
        throw ModelError("LQR '" + this->name() + "': no first gain at the design point s = " + row(s_design.data(), ns) +
                         ": " + e.what());
      }
    }
    for (int k = 0; k < nx; ++k) x_.push_back(std::make_unique<RealInput>(*this, numbered("x", k)));
    for (int k = 0; k < ns; ++k) s_.push_back(std::make_unique<RealInput>(*this, numbered("s", k)));
    for (int k = 0; k < nu; ++k) {
      u_.push_back(std::make_unique<RealOutput>(*this, numbered("u", k)));
      law_.push_back(this->equation(numbered("law_u", k)));
      u_bar_.push_back(this->discrete(numbered("u_bar", k), 0.0));
    }
    for (int k = 0; k < nx; ++k) x_bar_.push_back(this->discrete(numbered("x_bar", k), 0.0));
    for (int k = 0; k < nu * nx; ++k) K_.push_back(this->discrete(numbered("K", k), 0.0));
    for (int k = 0; k < nx * nx; ++k) P_.push_back(this->discrete(numbered("P", k), 0.0));
    for (int k = 0; k < ns; ++k) s_last_.push_back(this->discrete(numbered("s_solved", k), 0.0));
    solves_ = this->discrete("solves", 0.0);
    failed_ = this->discrete("failed_solves", 0.0);
  }
  std::string type_name() const override { return "control.LQR"; }

  RealInput& x(int k) const { return *x_.at(k); }
  RealInput& s(int k) const { return *s_.at(k); }
  RealOutput& u(int k) const { return *u_.at(k); }
  Discrete solves() const { return solves_; }
  Discrete failed_solves() const { return failed_; }
  const std::string& last_failure() const { return last_failure_; }

  template <class T> void equations(Local<T>& e) const {
    for (int i = 0; i < nu; ++i) {
      T v = T(e(u_bar_[i]));
      for (int j = 0; j < nx; ++j) v -= e(K_[i * nx + j]) * (e(x_[j]->u) - e(x_bar_[j]));
      e[law_[i]] = e(u_[i]->y) - select(v > u_max_[i], T(u_max_[i]), select(v < u_min_[i], T(u_min_[i]), v));
    }
  }
  double sample_period() const override { return Ts(); }
  std::vector<double> time_events(double t0, double) const override {
    return Ts() > 0 ? std::vector<double>{} : std::vector<double>{t0};  // the check at t0
  }
  int root_count() const override { return Ts() > 0 ? 0 : ns; }
  void roots(const Local<double>& e, double* g) const override {
    for (int k = 0; k < ns; ++k) {
      const double last = e(s_last_[k]);
      g[k] = threshold() * std::max(std::abs(last), 1e-12) - std::abs(e(s_[k]->u) - last);
    }
  }
  void reset(double, double* d) const override {
    if (!initial_.valid) return;
    write(initial_, [d](Discrete k, double v) { d[k.index] = v; });
    d[solves_.index] = 1.0;
  }

  void on_event(EventContext& ctx) const override {
    double s[ns > 0 ? ns : 1];
    bool moved = ctx(solves_) == 0.0;
    for (int k = 0; k < ns; ++k) {
      s[k] = ctx(s_[k]->u);
      const double last = ctx(s_last_[k]);
      moved = moved || std::abs(s[k] - last) > threshold() * std::max(std::abs(last), 1e-12);
    }
    if (ctx.kind == EventKind::Root) moved = true;  // the crossing is the move
    if (moved) solve(ctx, s);
  }

  // A, B of the model at (x, u, s), by forward AD: columns j < nx are d/dx_j, the rest d/du.
  void linearize(const double* x, const double* u, const double* s, Eigen::MatrixXd& A, Eigen::MatrixXd& B) const {
    D X[nx], U[nu > 0 ? nu : 1], F[nx];
    for (int j = 0; j < nx; ++j) {
      X[j] = D(x[j]);
      X[j].d[j] = 1.0;
    }
    for (int j = 0; j < nu; ++j) {
      U[j] = D(u[j]);
      U[j].d[nx + j] = 1.0;
    }
    model_.f(X, U, s, F);
    A.resize(nx, nx);
    B.resize(nx, nu);
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < nx; ++j) A(i, j) = F[i].d[j];
      for (int j = 0; j < nu; ++j) B(i, j) = F[i].d[nx + j];
    }
  }

 private:
  struct Design {
    bool valid = false;
    double x_bar[nx], u_bar[nu > 0 ? nu : 1], s[ns > 0 ? ns : 1];
    Eigen::MatrixXd K, P;
  };
  // Equilibrium, linearisation and CARE at s; P0 (nx*nx, row-major) warm-starts Newton-Kleinman.
  Design design(const double* s, const double* P0) const {
    Design out;
    model_.equilibrium(s, out.x_bar, out.u_bar);
    for (int k = 0; k < ns; ++k) out.s[k] = s[k];
    Eigen::MatrixXd A, B;
    linearize(out.x_bar, out.u_bar, s, A, B);
    CareSolution solution;
    try {
      solution = care(A, B, P0);
    } catch (const CareError& e) {
      // What the solver was given: the block's Q and R, the model's linearisation at s.
      throw CareError(std::string(e.what()) + "; the linearisation at the equilibrium x = " + row(out.x_bar, nx) +
                      ", u = " + row(out.u_bar, nu) + " gives A = " + matrix(A) + ", B = " + matrix(B) +
                      ", with Q = " + matrix(Q_) + ", R = " + matrix(R_));
    }
    out.K = solution.K;
    out.P = solution.X;
    out.valid = true;
    return out;
  }
  CareSolution care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const double* P0) const {
    CareSolution solution;
    if (P0) {
      Eigen::MatrixXd P(nx, nx);
      for (int k = 0; k < nx * nx; ++k) P(k / nx, k % nx) = P0[k];
      try {
        solution = refine_care(A, B, Q_, R_, P);
      } catch (const CareError&) {
        solution = solve_care(A, B, Q_, R_);
      }
    } else {
      solution = solve_care(A, B, Q_, R_);
    }
    return solution;
  }
  static std::string row(const double* v, int n) {
    std::ostringstream s;
    s.precision(6);
    s << "(";
    for (int k = 0; k < n; ++k) s << (k ? ", " : "") << v[k];
    s << ")";
    return s.str();
  }
  static std::string matrix(const Eigen::MatrixXd& M) {
    std::ostringstream s;
    s.precision(6);
    s << "[";
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      s << (i ? "; " : "");
      for (Eigen::Index j = 0; j < M.cols(); ++j) s << (j ? ", " : "") << M(i, j);
    }
    s << "]";
    return s.str();
  }
  template <class Set> void write(const Design& g, Set set) const {
    for (int k = 0; k < nx; ++k) set(x_bar_[k], g.x_bar[k]);
    for (int k = 0; k < nu; ++k) set(u_bar_[k], g.u_bar[k]);
    for (int k = 0; k < nu * nx; ++k) set(K_[k], g.K(k / nx, k % nx));
    for (int k = 0; k < nx * nx; ++k) set(P_[k], g.P(k / nx, k % nx));
    for (int k = 0; k < ns; ++k) set(s_last_[k], g.s[k]);
  }
  void solve(EventContext& ctx, const double* s) const {
    const bool have_gain = ctx(solves_) > 0.0;
    double P0[nx * nx];
    for (int k = 0; k < nx * nx; ++k) P0[k] = ctx(P_[k]);
    Design g;
    try {
      g = design(s, have_gain ? P0 : nullptr);
    } catch (const CareError& e) {
      last_failure_ = e.what();
      if (!have_gain)
        throw ComponentError("LQR '" + this->path() + "': no gain at t = " + std::to_string(ctx.t) + " s: " + e.what(),
                          ctx.t);
      ctx.set(failed_, ctx(failed_) + 1.0);  // keep the previous gain and equilibrium
      for (int k = 0; k < ns; ++k) ctx.set(s_last_[k], s[k]);
      return;
    }
    write(g, [&ctx](Discrete k, double v) { ctx.set(k, v); });
    ctx.set(solves_, ctx(solves_) + 1.0);
  }

 public:
  Parameter Ts, threshold;

 private:
  Model model_;
  Eigen::MatrixXd Q_, R_;
  std::vector<double> u_min_, u_max_;
  std::vector<std::unique_ptr<RealInput>> x_, s_;
  std::vector<std::unique_ptr<RealOutput>> u_;
  std::vector<Eq> law_;
  std::vector<Discrete> u_bar_, x_bar_, K_, P_, s_last_;
  Discrete solves_, failed_;
  Design initial_;  // designed for s_design at construction, if given
  mutable std::string last_failure_;
};

}  // namespace fchps::control
