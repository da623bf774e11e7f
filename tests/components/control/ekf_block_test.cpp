// The EKF block inside a simulation: an RC circuit measured through a
// noisy sampled voltage sensor; the block must reproduce the stand-alone
// filter fed with the same samples, and track the true voltage.
#include <gtest/gtest.h>

#include <cmath>

#include "fchps/components/control/ekf_block.hpp"
#include "fchps/components/control/sampled.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sensors.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "support.hpp"

namespace fchps::control {
namespace {

// dv/dt = (u - v) / tau, measured y = v.
struct RcModel {
  static constexpr int nx = 1, nu = 1, ny = 1;
  double tau = 1.0;
  template <class T> void f(const T* x, const double* u, T* dxdt) const { dxdt[0] = (u[0] - x[0]) / tau; }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0]; }
};

TEST(EKFBlock, MatchesTheStandaloneFilterAndTracksTheCircuit) {
  using Filter = ExtendedKalmanFilter<RcModel>;
  const double Ts = 0.05, sigma = 0.2;
  Filter::Options options{Ts, 10, Filter::NoiseDiscretization::VanLoan};
  const Filter::Vx x0(2.0);
  const Filter::Mx P0(4.0), Qc(1e-4);
  const Filter::My R(sigma * sigma);

  auto m = std::make_unique<Composite>("m");
  auto& source = m->add<electrical::ConstantVoltage>("source", 10.0);
  auto& r = m->add<electrical::Resistor>("r", 1e3);
  auto& c = m->add<electrical::Capacitor>("c", 1e-3);
  auto& g = m->add<electrical::Ground>("g");
  auto& sensor = m->add<electrical::VoltageSensor>("sensor");
  auto& noise = m->add<GaussianNoise>("noise", sigma, Ts, 5);
  auto& u = m->add<Constant>("u", 10.0);
  auto& ekf = m->add<EKFBlock<RcModel>>("ekf", RcModel{}, options, x0, P0, Qc, R);
  m->connect(source.p, r.p);
  m->connect(r.n, c.p);
  m->connect(c.n, source.n);
  m->connect(source.n, g.p);
  m->connect(c.p, sensor.p);
  m->connect(sensor.n, g.p);
  m->connect(sensor.v, noise.u);
  m->connect(noise.y, ekf.y(0));
  m->connect(u.y, ekf.u(0));
  SolverOptions so;
  so.t_end = 3.0;
  so.output_interval = Ts;
  so.rtol = 1e-10;
  so.atol = 1e-12;
  auto run = testing::simulate(std::move(m), so, {"ekf.x0", "c.v"});
  const auto est = run.column("ekf.x0"), v = run.column("c.v");

  // The same filter, fed the samples the block saw: the true voltage at t_k
  // plus the noise held from the previous sample (simultaneous samples read left limits).
  Filter reference(RcModel{}, options, x0, P0, Qc, R);
  double held_noise = 0.0;
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    if (k > 0) reference.predict(Filter::Vu(10.0));
    reference.update(Filter::Vu(10.0), Filter::Vy(v[k] + held_noise));
    held_noise = sigma * gaussian_sample(5, k);
    // The block's output at t_(k+1) (left limit) is the estimate made at t_k.
    EXPECT_NEAR(est[k + 1], reference.state()[0], 1e-9) << "sample " << k;
  }
  // It tracks the truth within a few posterior standard deviations at the end.
  const double sd = std::sqrt(reference.covariance()(0, 0));
  EXPECT_LT(sd, 0.1);
  EXPECT_NEAR(est.back(), v.back(), 4 * sd + 0.05);
}

}  // namespace
}  // namespace fchps::control
