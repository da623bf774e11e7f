// Sampled blocks: zero-order hold, seeded Gaussian measurement noise and a
// signal recorder. Each acts at t_k = offset + k Ts and holds its output
// until the next sample (the solver restarts only if a held value moved).
#pragma once

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "fchps/framework/model.hpp"

namespace fchps::control {

// y(t) = u(t_k) for t_k <= t < t_(k+1).
class ZeroOrderHold : public Atomic<ZeroOrderHold> {
 public:
  ZeroOrderHold(std::string name, double period, double offset = 0.0)
      : Atomic(std::move(name)),
        Ts(*this, "Ts", period, "s", "sample period", Bounds::positive()),
        offset(*this, "offset", offset, "s", "first sample time") {}
  std::string type_name() const override { return "control.ZeroOrderHold"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const { e[hold] = e(y.y) - e(held); }
  double sample_period() const override { return Ts(); }
  double sample_offset() const override { return offset(); }
  void on_event(EventContext& ctx) const override { ctx.set(held, ctx(u.u)); }

 private:
  Eq hold = equation("hold");
  Discrete held = discrete("held", 0.0);
 public:
  Parameter Ts, offset;
};

// Gaussian N(0, 1) number number k of stream `seed`: stateless (splitmix64
// + Box-Muller), so a run is reproducible and restartable at any sample.
inline double gaussian_sample(uint64_t seed, uint64_t k) {
  auto mix = [](uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  const uint64_t a = mix(seed * 0x100000001b3ULL ^ mix(2 * k)), b = mix(seed * 0x100000001b3ULL ^ mix(2 * k + 1));
  const double u1 = (static_cast<double>(a >> 11) + 0.5) * 0x1.0p-53;  // (0, 1)
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// y = u + n(t), n_k ~ N(0, sigma^2) drawn at each sample: a sensor with
// white measurement noise sampled at Ts. Held (default), n(t) = n_k on
// [t_k, t_k+1); or interpolated, n(t) moving linearly from n_k to n_k+1
// (band-limited noise: continuous, so its samples need no solver restart).
class GaussianNoise : public Atomic<GaussianNoise> {
 public:
  GaussianNoise(std::string name, double sigma, double period, uint64_t seed, bool interpolate = false)
      : Atomic(std::move(name)),
        sigma(*this, "sigma", sigma, "1", "standard deviation", Bounds::non_negative()),
        Ts(*this, "Ts", period, "s", "sample period", Bounds::positive()) {
    seed_ = seed;
    interpolate_ = interpolate;
  }
  std::string type_name() const override { return "control.GaussianNoise"; }
  RealInput u{*this, "u"};
  RealOutput y{*this, "y"};
  template <class T> void equations(Local<T>& e) const {
    e[noisy] = e(y.y) - e(u.u) - (e(noise) + e(slope) * (e.t - e(t_sample)));
  }
  double sample_period() const override { return Ts(); }
  bool continuous_events() const override { return interpolate_; }
  void on_event(EventContext& ctx) const override {
    const auto k = static_cast<uint64_t>(ctx(count));
    const double n_k = sigma() * gaussian_sample(seed_, k);
    if (interpolate_) {
      // Start from the value the ramp has now, computed as the residual computes it, so the
      // signal is continuous to the last bit (the solver then needs no restart); reach n_k+1 at t + Ts.
      const double now = k == 0 ? n_k : ctx(noise) + ctx(slope) * (ctx.t - ctx(t_sample));
      ctx.set(noise, now);
      ctx.set(slope, (sigma() * gaussian_sample(seed_, k + 1) - now) / Ts());
    } else {
      ctx.set(noise, n_k);
    }
    ctx.set(t_sample, ctx.t);
    ctx.set(count, ctx(count) + 1.0);
  }

 private:
  uint64_t seed_ = 0;
  bool interpolate_ = false;
  Eq noisy = equation("noisy");
  Discrete noise = discrete("noise", 0.0);
  Discrete slope = discrete("slope", 0.0);
  Discrete t_sample = discrete("t_sample", 0.0);
  Discrete count = discrete("count", 0.0);
 public:
  Parameter sigma, Ts;
};

// Records its input at each sample into memory (for a block-level log of a
// signal, e.g. what a digital controller saw). Output data, not state: it
// is kept across re-initialisations; clear() between runs.
class SignalRecorder : public Atomic<SignalRecorder> {
 public:
  SignalRecorder(std::string name, double period)
      : Atomic(std::move(name)), Ts(*this, "Ts", period, "s", "sample period", Bounds::positive()) {}
  std::string type_name() const override { return "control.SignalRecorder"; }
  RealInput u{*this, "u"};
  template <class T> void equations(Local<T>&) const {}
  double sample_period() const override { return Ts(); }
  void on_event(EventContext& ctx) const override { samples_.emplace_back(ctx.t, ctx(u.u)); }
  const std::vector<std::pair<double, double>>& samples() const { return samples_; }
  void clear() { samples_.clear(); }

 private:
  mutable std::vector<std::pair<double, double>> samples_;
 public:
  Parameter Ts;
};

}  // namespace fchps::control
