// The EKF as a sampled signal block: at each sample it reads the model
// inputs u and the measurements y, predicts from the previous sample
// (none at the first), updates, and holds the estimate on its outputs
// x0, x1, ... until the next sample (OutputHold::Zero), or moves them
// linearly from the previous estimate to the new one over the next sample
// period (OutputHold::Ramp, a first-order hold one sample late). A ramp is
// continuous, so the samples do not make the integrator restart (the
// solver skips the re-initialisation when an event leaves the residual
// unchanged); the price is one sample of delay. x and P live in the simulation's
// discrete states, not in the block, so a run restarts cleanly. Like every
// event handler it reads its inputs as they were just before the sampling
// instant (blocks sampled at the same instant all see the left limits).
#pragma once

#include <memory>
#include <vector>

#include "fchps/components/control/ekf.hpp"
#include "fchps/framework/model.hpp"
#include "fchps/framework/text.hpp"

namespace fchps::control {

template <class Model>
class EKFBlock : public Atomic<EKFBlock<Model>> {
  using Base = Atomic<EKFBlock<Model>>;
  static constexpr int nx = Model::nx, nu = Model::nu, ny = Model::ny;

 public:
  using Filter = ExtendedKalmanFilter<Model>;
  using Vx = typename Filter::Vx;
  using Mx = typename Filter::Mx;
  using My = typename Filter::My;

  enum class OutputHold { Zero, Ramp };

  EKFBlock(std::string name, Model model, typename Filter::Options options, Vx x0, Mx P0, Mx Qc, My Rd,
           OutputHold output_hold = OutputHold::Zero)
      : Base(std::move(name)),
        Ts(*this, "Ts", options.sample_time, "s", "sample period", Bounds::positive()),
        filter_(std::move(model), options, x0, P0, Qc, Rd) {
    for (int k = 0; k < nu; ++k) u_.push_back(std::make_unique<RealInput>(*this, numbered("u", k)));
    for (int k = 0; k < ny; ++k) y_.push_back(std::make_unique<RealInput>(*this, numbered("y", k)));
    for (int k = 0; k < nx; ++k) {
      x_hat_.push_back(std::make_unique<RealOutput>(*this, numbered("x", k)));
      hold_.push_back(this->equation(numbered("hold_x", k)));
      held_.push_back(this->discrete(numbered("x", k), x0[k]));
      ramp_from_.push_back(this->discrete(numbered("ramp_from", k), x0[k]));
      ramp_slope_.push_back(this->discrete(numbered("ramp_slope", k), 0.0));
    }
    ramp_t0_ = this->discrete("ramp_t0", 0.0);
    output_hold_ = output_hold;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j)
        P_.push_back(this->discrete(numbered("P", i) + "_" + std::to_string(j), P0(i, j)));  // "_": P1_11 is not P11_1
    for (int k = 0; k < nu; ++k) last_u_.push_back(this->discrete(numbered("u_prev", k), 0.0));
    started_ = this->discrete("started", 0.0);
    updates_ = this->discrete("updates", 0.0);
  }
  std::string type_name() const override { return "control.EKF"; }

  RealInput& u(int k) const { return *u_.at(k); }
  RealInput& y(int k) const { return *y_.at(k); }
  RealOutput& x(int k) const { return *x_hat_.at(k); }

  template <class T> void equations(Local<T>& e) const {
    if (output_hold_ == OutputHold::Zero) {
      for (int k = 0; k < nx; ++k) e[hold_[k]] = e(x_hat_[k]->y) - e(held_[k]);
    } else {
      const T since = e.t - e(ramp_t0_);
      for (int k = 0; k < nx; ++k) e[hold_[k]] = e(x_hat_[k]->y) - (e(ramp_from_[k]) + e(ramp_slope_[k]) * since);
    }
  }
  double sample_period() const override { return Ts(); }
  bool continuous_events() const override { return output_hold_ == OutputHold::Ramp; }

  void on_event(EventContext& ctx) const override {
    Vx x;
    Mx P;
    for (int i = 0; i < nx; ++i) {
      x[i] = ctx(held_[i]);
      for (int j = 0; j < nx; ++j) P(i, j) = ctx(P_[i * nx + j]);
    }
    typename Filter::Vu u;
    typename Filter::Vy y;
    for (int k = 0; k < nu; ++k) u[k] = ctx(u_[k]->u);
    for (int k = 0; k < ny; ++k) y[k] = ctx(y_[k]->u);
    filter_.set_estimate(x, P);
    if (ctx(started_) > 0.5) filter_.predict(last_u(ctx));
    filter_.update(u, y);
    for (int i = 0; i < nx; ++i) {
      // The ramp starts where the output is now (continuity) and reaches the new estimate after Ts.
      const double now = ctx(ramp_from_[i]) + ctx(ramp_slope_[i]) * (ctx.t - ctx(ramp_t0_));
      ctx.set(ramp_from_[i], ctx(started_) > 0.5 ? now : filter_.state()[i]);
      ctx.set(ramp_slope_[i], ctx(started_) > 0.5 ? (filter_.state()[i] - now) / Ts() : 0.0);
      ctx.set(held_[i], filter_.state()[i]);
      for (int j = 0; j < nx; ++j) ctx.set(P_[i * nx + j], filter_.covariance()(i, j));
    }
    for (int k = 0; k < nu; ++k) ctx.set(last_u_[k], u[k]);
    ctx.set(ramp_t0_, ctx.t);
    ctx.set(started_, 1.0);
    ctx.set(updates_, ctx(updates_) + 1.0);
  }
  Discrete updates() const { return updates_; }  // measurement updates done
  const Filter& filter() const { return filter_; }

 private:
  // The input applied over the interval that just ended (zero-order hold of u).
  typename Filter::Vu last_u(EventContext& ctx) const {
    typename Filter::Vu u;
    for (int k = 0; k < nu; ++k) u[k] = ctx(last_u_[k]);
    return u;
  }

 public:
  Parameter Ts;

 private:
  mutable Filter filter_;  // scratch for the update; the estimate itself is in the discrete states
  std::vector<std::unique_ptr<RealInput>> u_, y_;
  std::vector<std::unique_ptr<RealOutput>> x_hat_;
  std::vector<Eq> hold_;
  std::vector<Discrete> held_, P_, last_u_;
  Discrete started_, updates_, ramp_t0_;
  std::vector<Discrete> ramp_from_, ramp_slope_;
  OutputHold output_hold_;
};

}  // namespace fchps::control
