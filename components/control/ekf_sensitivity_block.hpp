// The sensitivity of an EKF's output to its model's parameters, as a sampled
// block beside the filter: the same inputs, the same sampling instants (left
// limits), the same recursion, run on Dual<Np> (ExtendedKalmanFilter<Model,
// Dual<Np>>). The caller seeds the model's parameters (lane j = d/d theta_j),
// so the lanes are exact derivatives at fixed measurements, through the gain,
// the Joseph update and the Van Loan noise.
//
// Outputs, as ramps (EKFBlock's OutputHold::Ramp: a first-order hold one
// sample late, continuous, so that their integrals match the filter's own;
// it shadows a filter with that hold):
//   value = g(x_hat), the filtered quantity itself (it must equal the double
//           filter's, a check that the two runs saw the same samples);
//   d(j)  = d g(x_hat) / d theta_j, j < Np.
// g is a functor, template <class T> T operator()(const T* x) const. The
// estimate and its covariance, with every lane, are discrete states.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fchps/components/control/ekf.hpp"
#include "fchps/framework/model.hpp"
#include "fchps/framework/text.hpp"

namespace fchps::control {

template <class Model, int Np, class Output>
class EKFSensitivityBlock : public Atomic<EKFSensitivityBlock<Model, Np, Output>> {
  using Base = Atomic<EKFSensitivityBlock<Model, Np, Output>>;
  static constexpr int nx = Model::nx, nu = Model::nu, ny = Model::ny;
  static constexpr int lanes = Np + 1;  // the value and Np derivatives

 public:
  using D = Dual<Np>;
  using Filter = ExtendedKalmanFilter<Model, D>;

  EKFSensitivityBlock(std::string name, Model seeded_model, typename Filter::Options options,
                      const Eigen::Matrix<double, nx, 1>& x0, const Eigen::Matrix<double, nx, nx>& P0,
                      const Eigen::Matrix<double, nx, nx>& Qc, const Eigen::Matrix<double, ny, ny>& Rd, Output g)
      : Base(std::move(name)),
        Ts(*this, "Ts", options.sample_time, "s", "sample period", Bounds::positive()),
        filter_(std::move(seeded_model), options, x0.template cast<D>(), P0.template cast<D>(),
                Qc.template cast<D>(), Rd.template cast<D>()),
        g_(std::move(g)) {
    for (int k = 0; k < nu; ++k) u_.push_back(std::make_unique<RealInput>(*this, numbered("u", k)));
    for (int k = 0; k < ny; ++k) y_.push_back(std::make_unique<RealInput>(*this, numbered("y", k)));
    for (int j = 0; j < lanes; ++j) {
      const std::string name = j == 0 ? "value" : numbered("d", j - 1);
      out_.push_back(std::make_unique<RealOutput>(*this, name));
      hold_.push_back(this->equation("hold_" + name));
      // Before the first sample the output is g(x0), and x0 does not depend on the parameters.
      ramp_from_.push_back(this->discrete("ramp_from_" + name, j == 0 ? g_(x0.data()) : 0.0));
      ramp_slope_.push_back(this->discrete("ramp_slope_" + name, 0.0));
    }
    // x_hat and P with their lanes: entry e, lane j at e * lanes + j (lane 0 = the value).
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < lanes; ++j) x_.push_back(this->discrete(lane_name(numbered("x", i), j), j ? 0.0 : x0[i]));
    for (int i = 0; i < nx; ++i)
      for (int k = 0; k < nx; ++k)
        for (int j = 0; j < lanes; ++j)
          P_.push_back(this->discrete(lane_name(numbered("P", i) + "_" + std::to_string(k), j), j ? 0.0 : P0(i, k)));
    for (int k = 0; k < nu; ++k) last_u_.push_back(this->discrete(numbered("u_prev", k), 0.0));
    started_ = this->discrete("started", 0.0);
    ramp_t0_ = this->discrete("ramp_t0", 0.0);
  }
  std::string type_name() const override { return "control.EKFSensitivity"; }

  RealInput& u(int k) const { return *u_.at(k); }
  RealInput& y(int k) const { return *y_.at(k); }
  RealOutput& value() const { return *out_[0]; }
  RealOutput& d(int j) const { return *out_.at(j + 1); }

  template <class T> void equations(Local<T>& e) const {
    const T since = e.t - e(ramp_t0_);
    for (int j = 0; j < lanes; ++j) e[hold_[j]] = e(out_[j]->y) - (e(ramp_from_[j]) + e(ramp_slope_[j]) * since);
  }
  double sample_period() const override { return Ts(); }
  bool continuous_events() const override { return true; }

  void on_event(EventContext& ctx) const override {
    typename Filter::Vx x;
    typename Filter::Mx P;
    for (int i = 0; i < nx; ++i) {
      x[i] = load(ctx, x_, i);
      for (int k = 0; k < nx; ++k) P(i, k) = load(ctx, P_, i * nx + k);
    }
    typename Filter::Vu u;
    typename Filter::Measurement y;
    for (int k = 0; k < nu; ++k) u[k] = ctx(u_[k]->u);
    for (int k = 0; k < ny; ++k) y[k] = ctx(y_[k]->u);
    filter_.set_estimate(x, P);
    const bool started = ctx(started_) > 0.5;
    if (started) {
      typename Filter::Vu u_prev;
      for (int k = 0; k < nu; ++k) u_prev[k] = ctx(last_u_[k]);
      filter_.predict(u_prev);
    }
    filter_.update(u, y);
    const D out = g_(filter_.state().data());
    if (!isfinite(out))
      throw std::runtime_error("EKF sensitivity '" + this->path() + "': the output or its derivatives are not finite at t = " +
                               std::to_string(ctx.t) + " s");
    for (int j = 0; j < lanes; ++j) {
      const double target = j == 0 ? out.v : out.d[j - 1];
      // As EKFBlock: the ramp starts where the output is now and reaches the new value after Ts.
      const double now = ctx(ramp_from_[j]) + ctx(ramp_slope_[j]) * (ctx.t - ctx(ramp_t0_));
      ctx.set(ramp_from_[j], started ? now : target);
      ctx.set(ramp_slope_[j], started ? (target - now) / Ts() : 0.0);
    }
    for (int i = 0; i < nx; ++i) {
      store(ctx, x_, i, filter_.state()[i]);
      for (int k = 0; k < nx; ++k) store(ctx, P_, i * nx + k, filter_.covariance()(i, k));
    }
    for (int k = 0; k < nu; ++k) ctx.set(last_u_[k], u[k]);
    ctx.set(ramp_t0_, ctx.t);
    ctx.set(started_, 1.0);
  }

 public:
  Parameter Ts;

 private:
  static std::string lane_name(const std::string& entry, int j) {
    return j == 0 ? entry : entry + "_d" + std::to_string(j - 1);
  }
  static D load(const EventContext& ctx, const std::vector<Discrete>& slots, int entry) {
    D v(ctx(slots[entry * lanes]));
    for (int j = 0; j < Np; ++j) v.d[j] = ctx(slots[entry * lanes + 1 + j]);
    return v;
  }
  static void store(EventContext& ctx, const std::vector<Discrete>& slots, int entry, const D& v) {
    ctx.set(slots[entry * lanes], v.v);
    for (int j = 0; j < Np; ++j) ctx.set(slots[entry * lanes + 1 + j], v.d[j]);
  }

  mutable Filter filter_;  // scratch for the update; the estimate itself is in the discrete states
  Output g_;
  std::vector<std::unique_ptr<RealInput>> u_, y_;
  std::vector<std::unique_ptr<RealOutput>> out_;
  std::vector<Eq> hold_;
  std::vector<Discrete> ramp_from_, ramp_slope_, x_, P_, last_u_;
  Discrete started_, ramp_t0_;
};

}  // namespace fchps::control
