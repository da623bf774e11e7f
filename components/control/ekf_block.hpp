// The EKF as a sampled signal block: at each sample it reads the model
// inputs u and the measurements y, predicts from the previous sample
// (none at the first), updates, and holds the estimate on its outputs
// x0, x1, ... until the next sample. x and P live in the simulation's
// discrete states, not in the block, so a run restarts cleanly. Like every
// event handler it reads its inputs as they were just before the sampling
// instant (blocks sampled at the same instant all see the left limits).
#pragma once

#include <memory>
#include <vector>

#include "components/control/ekf.hpp"
#include "framework/model.hpp"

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

  EKFBlock(std::string name, Model model, typename Filter::Options options, Vx x0, Mx P0, Mx Qc, My Rd)
      : Base(std::move(name)),
        Ts(*this, "Ts", options.sample_time, "s", "sample period", Bounds::positive()),
        filter_(std::move(model), options, x0, P0, Qc, Rd) {
    for (int k = 0; k < nu; ++k) u_.push_back(std::make_unique<RealInput>(*this, "u" + std::to_string(k)));
    for (int k = 0; k < ny; ++k) y_.push_back(std::make_unique<RealInput>(*this, "y" + std::to_string(k)));
    for (int k = 0; k < nx; ++k) {
      x_hat_.push_back(std::make_unique<RealOutput>(*this, "x" + std::to_string(k)));
      hold_.push_back(this->equation("hold_x" + std::to_string(k)));
      held_.push_back(this->discrete("x" + std::to_string(k), x0[k]));
    }
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j)
        P_.push_back(this->discrete("P" + std::to_string(i) + std::to_string(j), P0(i, j)));
    for (int k = 0; k < nu; ++k) last_u_.push_back(this->discrete("u_prev" + std::to_string(k), 0.0));
    started_ = this->discrete("started", 0.0);
  }
  std::string type_name() const override { return "control.EKF"; }

  RealInput& u(int k) const { return *u_.at(k); }
  RealInput& y(int k) const { return *y_.at(k); }
  RealOutput& x(int k) const { return *x_hat_.at(k); }

  template <class T> void equations(Local<T>& e) const {
    for (int k = 0; k < nx; ++k) e[hold_[k]] = e(x_hat_[k]->y) - e(held_[k]);
  }
  double sample_period() const override { return Ts(); }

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
      ctx.set(held_[i], filter_.state()[i]);
      for (int j = 0; j < nx; ++j) ctx.set(P_[i * nx + j], filter_.covariance()(i, j));
    }
    for (int k = 0; k < nu; ++k) ctx.set(last_u_[k], u[k]);
    ctx.set(started_, 1.0);
  }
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
  Discrete started_;
};

}  // namespace fchps::control
