// Continuous-discrete Extended Kalman Filter on a model with compile-time sizes.
//
// The model is continuous in time and sampled every Ts, with u held over the
// sample (zero-order hold):
//   dx/dt = f(x, u) + w(t),  E[w(t) w(s)^T] = Qc delta(t - s)
//   y_k   = h(x_k, u_k) + v_k,  v_k ~ N(0, Rd)
//
// A model provides
//   static constexpr int nx, nu, ny;
//   template <class T> void f(const T* x, const double* u, T* dxdt) const;
//   template <class T> void h(const T* x, const double* u, T* y) const;
// written once for any scalar T (double or Dual, see framework/scalar.hpp).
// Jacobians are never written by hand: f and h run on Dual<nx> seeded with the
// identity. The mean is propagated by `substeps` RK4 steps done in Dual
// arithmetic, so F is the exact derivative of the discrete map the filter
// actually uses, not an approximation of the ODE's sensitivity.
// A model may declare `static constexpr bool affine_in_x = true;` when f is
// A x + b(u) with A fixed (written so that no product of two x-dependent
// values appears). Then F is the same at every sample: it is kept with the A
// it was computed for, and while A is unchanged the mean is stepped on
// Dual<0> (the Dual steps' value arithmetic without lanes: bit for bit their
// values) and the kept F serves again.
//
// The filter's own scalar S is double. With S = Dual<M> (and a model whose
// parameters are Dual<M>) the whole recursion (gain, Joseph update, Van Loan
// noise) carries M derivative lanes: the estimate's exact sensitivity to the
// model parameters at fixed measurements. Inputs and measurements stay double.
#pragma once

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "fchps/framework/dual.hpp"
#include "fchps/framework/dual_eigen.hpp"
#include "fchps/framework/scalar.hpp"

namespace fchps::control {

enum class EkfNoiseDiscretization {
  FirstOrder,  // Qd = Qc Ts: cheap, good when Ts is small against the dynamics
  VanLoan,     // Qd = int_0^Ts e^(A s) Qc e^(A^T s) ds, exact for the linearisation A
};
struct EkfOptions {
  double sample_time;
  int substeps = 10;  // RK4 steps per sample
  EkfNoiseDiscretization noise = EkfNoiseDiscretization::VanLoan;
};

template <class Model, class S = double>
class ExtendedKalmanFilter {
 public:
  static constexpr int nx = Model::nx, nu = Model::nu, ny = Model::ny;
  static_assert(nx >= 1 && ny >= 1 && nu >= 0, "model sizes: nx >= 1, ny >= 1, nu >= 0");

  using Scalar = S;
  using Vx = Eigen::Matrix<S, nx, 1>;
  using Mx = Eigen::Matrix<S, nx, nx>;
  using Vy = Eigen::Matrix<S, ny, 1>;
  using My = Eigen::Matrix<S, ny, ny>;
  using Myx = Eigen::Matrix<S, ny, nx>;
  using Vu = Eigen::Matrix<double, nu, 1>;           // inputs: data
  using Measurement = Eigen::Matrix<double, ny, 1>;  // y: data

  using NoiseDiscretization = EkfNoiseDiscretization;
  using Options = EkfOptions;

  ExtendedKalmanFilter(Model model, Options options, Vx x0, Mx P0, Mx Qc, My Rd)
      : model_(std::move(model)), options_(options), x_(x0), P_(P0), Qc_(Qc), R_(Rd) {
    require(std::isfinite(options_.sample_time) && options_.sample_time > 0,
            "options.sample_time must be positive and finite");
    require(options_.substeps >= 1, "options.substeps must be at least 1");
    require(all_finite(x_), "x0 must be finite");
    require(is_covariance(P_, false), "P0 must be finite, symmetric and positive semi-definite");
    require(is_covariance(Qc_, false), "Qc must be finite, symmetric and positive semi-definite");
    require(is_covariance(R_, true), "Rd must be finite, symmetric and positive definite");
    // Accepted up to round-off; store exactly symmetric copies.
    P_ = symmetrised(P_);
    Qc_ = symmetrised(Qc_);
    R_ = symmetrised(R_);
  }

  // Time update over one sample: x = phi(x, u), P = F P F^T + Qd.
  void predict(const Vu& u) {
    require(u.allFinite(), "u must be finite");
    const Mx Qd = process_noise(x_, u);  // linearised at the estimate the step starts from
    const auto [x_next, F] = discrete_step(x_, u);
    x_ = x_next;
    P_ = symmetrised(F * P_ * F.transpose() + Qd);
  }

  // Measurement update with y = h(x, u) + v. Returns the innovation y - h(x_prior, u).
  Vy update(const Vu& u, const Measurement& y) {
    require(u.allFinite(), "u must be finite");
    require(y.allFinite(), "y must be finite");
    Myx H;
    const Vy innovation = y.template cast<S>() - measurement(x_, u, &H);
    const My Sy = H * P_ * H.transpose() + R_;
    // K = P H^T Sy^-1. Sy and P are symmetric, so K^T solves Sy K^T = H P:
    // a Cholesky solve, better conditioned than forming Sy^-1.
    const Eigen::LLT<My> Sy_factor(Sy);
    if (Sy_factor.info() != Eigen::Success)
      throw std::runtime_error("ExtendedKalmanFilter::update: innovation covariance is not positive definite");
    const Eigen::Matrix<S, nx, ny> K = Sy_factor.solve(H * P_).transpose();
    // Joseph form: a sum of two PSD terms, so P stays PSD under round-off in K,
    // where the short form (I - K H) P can lose definiteness.
    const Mx I_KH = Mx::Identity() - K * H;
    P_ = symmetrised(I_KH * P_ * I_KH.transpose() + K * R_ * K.transpose());
    x_ += K * innovation;
    return innovation;
  }

  const Vx& state() const { return x_; }
  const Mx& covariance() const { return P_; }
  // Restores an estimate kept elsewhere (a signal block keeps x and P as
  // discrete states of the simulation, so that a run is restartable).
  void set_estimate(const Vx& x, const Mx& P) {
    // The filter's own estimate handed back (a block's every sample) is
    // taken as it is: its P came from the Joseph form, PSD by construction,
    // and the check's eigenvalues cost more than the step (sim1: 1.5 %).
    if constexpr (std::is_same_v<S, double>)
      if (x == x_ && P == P_) return;
    require(all_finite(x), "x must be finite");
    require(is_covariance(P, false), "P must be finite, symmetric and positive semi-definite");
    x_ = x;
    P_ = symmetrised(P);
  }
  const Options& options() const { return options_; }
  // Steps that reused a kept F (models affine in x; see the top of the file).
  long steps_with_kept_jacobian() const { return step_memo_.served; }

  // The discrete map x_(k+1) = phi(x_k, u_k) (substeps RK4 steps over Ts) and
  // F = d phi / d x, exact to round-off because the steps run on Dual<nx>.
  std::pair<Vx, Mx> discrete_step(const Vx& x, const Vu& u) const {
    std::pair<Vx, Mx> result;
    [[maybe_unused]] Mx A;
    if constexpr (kAffine) {
      A = drift_jacobian(x, u);
      if (step_memo_.valid && step_memo_.A == A) {
        std::array<Dual<0, S>, nx> X;  // Dual's value arithmetic without lanes (it divides by reciprocals)
        for (int i = 0; i < nx; ++i) X[i] = x[i];
        rk4_steps(X, u);
        for (int i = 0; i < nx; ++i) result.first[i] = X[i].v;
        result.second = step_memo_.F;
        ++step_memo_.served;
        return result;
      }
    }
    State X = seeded(x);
    rk4_steps(X, u);
    unpack(X, result.first, result.second);
    if constexpr (kAffine) step_memo_ = {true, A, result.second, step_memo_.served};
    return result;
  }

  // y = h(x, u); with H given, also H = dh/dx.
  Vy measurement(const Vx& x, const Vu& u, Myx* H = nullptr) const {
    const State X = seeded(x);
    std::array<D, ny> Y;
    model_.h(X.data(), u.data(), Y.data());
    Vy y;
    for (int i = 0; i < ny; ++i) {
      y[i] = Y[i].v;
      if (H)
        for (int j = 0; j < nx; ++j) (*H)(i, j) = Y[i].d[j];
    }
    return y;
  }

  // The discrete process noise covariance Qd that predict() adds at (x, u);
  // public so that a simulation can draw its process noise from the very Qd
  // the filter assumes.
  Mx process_noise(const Vx& x, const Vu& u) const {
    const S Ts(options_.sample_time);
    if (options_.noise == NoiseDiscretization::FirstOrder) return Qc_ * Ts;
    // Van Loan (1978): with M = [[-A, Qc], [0, A^T]] Ts,
    //   expm(M) = [[e^(-A Ts), Phi^-1 Qd], [0, Phi^T]],  Phi = e^(A Ts),
    // so Phi = (lower-right block)^T and Qd = Phi (upper-right block).
    // (Noise enters every state directly: G = I, so G Qc G^T = Qc.)
    const Mx A = drift_jacobian(x, u);
    // Qd depends on A alone (Qc and Ts are fixed): a model linear in x (the
    // SPM's diffusion) has the same A at every sample, and the last Qd then
    // serves again, bit for bit, without another 2nx x 2nx exponential.
    if constexpr (std::is_same_v<S, double>)
      if (noise_memo_.valid && noise_memo_.A == A) return noise_memo_.Qd;
    Eigen::Matrix<S, 2 * nx, 2 * nx> M;
    // Fixed-size blocks rather than the comma initializer: for nx = 1, GCC 12
    // reads the latter's packet copy as out of bounds (-Warray-bounds).
    M.template topLeftCorner<nx, nx>() = -A;
    M.template topRightCorner<nx, nx>() = Qc_;
    M.template bottomLeftCorner<nx, nx>().setZero();
    M.template bottomRightCorner<nx, nx>() = A.transpose();
    const Eigen::Matrix<S, 2 * nx, 2 * nx> MTs = M * Ts;
    const Eigen::Matrix<S, 2 * nx, 2 * nx> E = matrix_exp(MTs);
    const Mx Phi = E.template bottomRightCorner<nx, nx>().transpose();
    const Mx Qd = symmetrised(Phi * E.template topRightCorner<nx, nx>());
    if constexpr (std::is_same_v<S, double>) noise_memo_ = {true, A, Qd};
    return Qd;
  }

 private:
  using D = Dual<nx, S>;
  using State = std::array<D, nx>;
  static constexpr bool kAffine = [] {
    if constexpr (requires { Model::affine_in_x; }) return Model::affine_in_x && std::is_same_v<S, double>;
    return false;
  }();

  // `substeps` RK4 steps over Ts on X (Dual with or without lanes: the same value arithmetic).
  template <class T>
  void rk4_steps(std::array<T, nx>& X, const Vu& u) const {
    const double dt = options_.sample_time / options_.substeps;
    std::array<T, nx> k1, k2, k3, k4, stage;
    for (int s = 0; s < options_.substeps; ++s) {
      model_.f(X.data(), u.data(), k1.data());
      for (int i = 0; i < nx; ++i) stage[i] = X[i] + (0.5 * dt) * k1[i];
      model_.f(stage.data(), u.data(), k2.data());
      for (int i = 0; i < nx; ++i) stage[i] = X[i] + (0.5 * dt) * k2[i];
      model_.f(stage.data(), u.data(), k3.data());
      for (int i = 0; i < nx; ++i) stage[i] = X[i] + dt * k3[i];
      model_.f(stage.data(), u.data(), k4.data());
      for (int i = 0; i < nx; ++i) X[i] += (dt / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
  }
  // A = df/dx at (x, u).
  Mx drift_jacobian(const Vx& x, const Vu& u) const {
    const State X = seeded(x);
    State dXdt;
    model_.f(X.data(), u.data(), dXdt.data());
    Mx A;
    Vx unused;
    unpack(dXdt, unused, A);
    return A;
  }

  // x with dx_i/dx_j = delta_ij in the derivative lanes.
  static State seeded(const Vx& x) {
    State X;
    for (int i = 0; i < nx; ++i) {
      X[i] = D(x[i]);
      X[i].d[i] = 1.0;
    }
    return X;
  }
  static void unpack(const State& X, Vx& value, Mx& jacobian) {
    for (int i = 0; i < nx; ++i) {
      value[i] = X[i].v;
      for (int j = 0; j < nx; ++j) jacobian(i, j) = X[i].d[j];
    }
  }
  template <class Derived>
  static typename Derived::PlainObject symmetrised(const Eigen::MatrixBase<Derived>& M) {
    const typename Derived::PlainObject Sym = M;  // evaluate once: M may be a product expression
    return (Sym + Sym.transpose()) * typename Derived::Scalar(0.5);
  }
  // Finite, symmetric to round-off (relative to the largest entry), and
  // eigenvalues >= 0 (or > 0 when strict) up to n eps |M|; judged on the values.
  template <class Derived>
  static bool is_covariance(const Eigen::MatrixBase<Derived>& dual_or_double, bool strict) {
    using Matrix = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
    if (!all_finite(dual_or_double)) return false;  // values and derivative lanes
    const Matrix M = values_of(dual_or_double);
    const double scale = M.cwiseAbs().maxCoeff();
    if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-10 * scale) return false;
    const Eigen::SelfAdjointEigenSolver<Matrix> eig(symmetrised(M), Eigen::EigenvaluesOnly);
    if (eig.info() != Eigen::Success) return false;
    const double tol = M.rows() * std::numeric_limits<double>::epsilon() * scale;
    const double lowest = eig.eigenvalues().minCoeff();
    return strict ? lowest > tol : lowest >= -tol;
  }
  static void require(bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("ExtendedKalmanFilter: ") + what);
  }

  Model model_;
  Options options_;
  Vx x_;
  Mx P_, Qc_;
  struct NoiseMemo {  // the last Van Loan Qd and the A it was computed for (S = double)
    bool valid = false;
    Mx A, Qd;
  };
  mutable NoiseMemo noise_memo_;
  struct StepMemo {  // F of the last Dual step and the A it was taken with (affine models)
    bool valid = false;
    Mx A, F;
    long served = 0;  // steps that used it
  };
  mutable StepMemo step_memo_;
  My R_;
};

}  // namespace fchps::control
