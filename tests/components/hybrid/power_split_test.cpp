// The FCHPS controller parts on their own: the air-flow controller (eq. 2
// exact at steady state: it brings the fuel cell to lambda_O2 = 2), the LQ
// power-split model (eqs. 18, 20, 22), the SPM with the anode surface lag,
// the EKF block's ramped output and the interpolated noise (both continuous,
// so their samples cost no restart).
#include <gtest/gtest.h>

#include <cmath>

#include "fchps/components/battery/pack.hpp"
#include "fchps/components/battery/spm.hpp"
#include "fchps/components/control/continuous.hpp"
#include "fchps/components/control/ekf_block.hpp"
#include "fchps/components/control/sampled.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/components/fuelcell/air_flow_controller.hpp"
#include "fchps/components/fuelcell/fuel_cell_system.hpp"
#include "fchps/components/hybrid/power_split.hpp"
#include "support.hpp"
#include "fchps/systems/fuelcell_systems.hpp"

namespace fchps {
namespace {

// Fuel cell at a constant stack current with the air-flow controller closing the loop.
std::unique_ptr<Component> fuel_cell_with_air_control(double I_st) {
  auto sys = std::make_unique<Composite>("m");
  auto& fc = sys->add<fuelcell::FuelCellSystem>("fc");
  auto& load = sys->add<electrical::ConstantCurrent>("load", I_st);
  auto& ground = sys->add<electrical::Ground>("ground");
  auto& ctrl = sys->add<fuelcell::AirFlowController>("air_ctrl");
  sys->connect(fc.p(), load.p);
  sys->connect(load.n, fc.n());
  sys->connect(fc.n(), ground.p);
  sys->connect(fc.port("I_st"), ctrl.I_st);
  sys->connect(fc.port("W_cp"), ctrl.W_cp);
  sys->connect(ctrl.v_cm, fc.v_cm());
  return sys;
}

TEST(AirFlowController, ReferenceFlowOfEquationTwoGivesLambdaTwoAtSteadyState) {
  // eq. (2): n M_O2 (1 + omega_atm) / (4 F x_O2,atm), omega_atm = 0.0099, x_O2 = 0.233 (dry air).
  // (hand values rounded: 1e-3 relative)
  EXPECT_NEAR(fuelcell::air_flow_per_ampere(), 381 * 0.032 * 1.00993 / (4 * 96485 * 0.23301), 1e-3 * 1.37e-4);
  for (double I : {100.0, 191.0}) {
    auto model = fuel_cell_with_air_control(I);
    SolverOptions o = fc_options(1.0, 0.5);
    o.steady_states.push_back("air_ctrl.I");
    o.start_values = fc_steady_values(I);  // the open-loop steady state at the feed-forward voltage
    auto run = testing::simulate(std::move(model), o, {"fc.lambda_O2", "fc.W_cp", "air_ctrl.W_cp_ref", "fc.v_cm"});
    EXPECT_NEAR(run.column("fc.lambda_O2").back(), 2.0, 1e-5) << I << " A";
    EXPECT_NEAR(run.column("fc.W_cp").back(), run.column("air_ctrl.W_cp_ref").back(), 1e-6 * run.column("fc.W_cp").back())
        << I << " A";  // the PI integral has removed the error (to the smoothing of the flow clip)
    EXPECT_NEAR(run.column("air_ctrl.W_cp_ref").back(), fuelcell::air_flow_per_ampere() * 2.0 * I, 1e-12);
    // The feed-forward (eq. 16) alone is within a few volts of the voltage that gives lambda = 2.
    EXPECT_NEAR(run.column("fc.v_cm").back(), fuelcell::feed_forward_v_cm(I), 6.0) << I << " A";
  }
}

TEST(AirFlowController, ClampsTheMotorVoltageWithAntiWindup) {
  fuelcell::AirFlowController c("c");
  // No flow yet and a large integral: the PI asks for more than v_max; the output is clamped and
  // the integral is pulled back (dI/dt = Ki e + (v - v_unclamped) / T_t).
  const double I_st = 200.0, W_ref = fuelcell::air_flow_per_ampere() * 2.0 * I_st, integral = 100.0;
  const auto r = testing::local_residuals(
      c, {{"I_st", I_st}, {"W_cp", 0.0}, {"W_cp_ref", W_ref}, {"v_cm", 250.0}, {"I", integral}}, {{"I", 0.0}});
  ASSERT_EQ(r.size(), 3u);  // reference, output, integral
  EXPECT_NEAR(r[0], 0.0, 1e-15);
  EXPECT_NEAR(r[1], 0.0, 1e-12);  // v_cm = v_max
  const double unclamped = 20.16 + 0.712 * I_st + 1.5e3 * W_ref + integral;
  ASSERT_GT(unclamped, 250.0);
  EXPECT_NEAR(r[2], -(2.5e4 * W_ref + (250.0 - unclamped) / 0.06), 1e-9);
}

TEST(PowerSplitModel, EquilibriumIsAnEquilibriumAndTheJacobianIsEquationTwentyTwo) {
  const auto pack = battery::paper_pack();
  hybrid::PowerSplitModel m{battery::pack_ocv_table(pack)};
  m.L_H = 0.5;
  m.Q_max_C = 36e3;
  const double s[2] = {30e3, 250.0};
  double x[2], u[1], f[2];
  m.equilibrium(s, x, u);
  m.f(x, u, s, f);
  EXPECT_NEAR(f[0], 0.0, 1e-12);
  EXPECT_NEAR(f[1], 0.0, 1e-15);
  EXPECT_NEAR(m.ocv.voltage(0.8), pack.ocv(0.8), 1e-9);  // the pack OCV of the battery model (105.4 V)
  // Jacobian by AD against eq. (22) written out.
  Dual<3> X[2] = {Dual<3>(x[0]), Dual<3>(x[1])}, U[1] = {Dual<3>(u[0])}, F[2];
  X[0].d[0] = X[1].d[1] = U[0].d[2] = 1.0;
  m.f(X, U, s, F);
  const double v = m.ocv.voltage(0.8), dv = m.ocv.slope(0.8);
  EXPECT_NEAR(F[0].d[0], 0.0, 1e-15);
  EXPECT_NEAR(F[0].d[1], -dv / m.L_H, 1e-12);
  EXPECT_NEAR(F[1].d[0], 1.0 / m.Q_max_C, 1e-18);
  EXPECT_NEAR(F[1].d[1], s[0] * dv / (m.Q_max_C * v * v), 1e-15);
  EXPECT_NEAR(F[0].d[2], s[1] / m.L_H, 1e-12);
  EXPECT_NEAR(F[1].d[2], 0.0, 1e-18);
}

TEST(SpmWithAnodeLag, SurfaceLagStartsAtRestAndTendsToTheParabolicProfile) {
  const auto pack = battery::paper_pack();
  battery::SpmWithAnodeLag<4> m{battery::SingleParticleModel<4>::from(pack.cell, 0.5)};
  auto x = m.uniform_state(0.5);
  const double I[1] = {10.0};
  double y[1];
  // At rest the two voltages agree (no flux term).
  const double I0[1] = {0.0};
  m.h(x.data(), I0, y);
  EXPECT_NEAR(y[0], m.spm.voltage(x.data(), 0.0), 1e-12);
  // Under current the lag model starts above the quasi-steady one (less anode depletion) ...
  m.h(x.data(), I, y);
  const double v_start = y[0], v_quasi = m.spm.voltage(x.data(), 10.0);
  EXPECT_GT(v_start, v_quasi);
  // ... and the lag state reaches -0.75 j / D (the parabolic profile) after many R^2 / (30 D).
  const double tau = m.spm.R_s_n * m.spm.R_s_n / (30.0 * m.spm.D_s_n);
  double z = 0.0;
  for (int k = 0; k < 20000; ++k) {
    double dx[5];
    x[4] = z;
    m.f(x.data(), I0, dx);  // cathode at rest: only the lag state moves
    const double jc = m.anode_flux(10.0);
    z += (10.0 * tau / 20000.0) * (-30.0 * m.spm.D_s_n / (m.spm.R_s_n * m.spm.R_s_n) * z -
                                   45.0 / (2.0 * m.spm.R_s_n * m.spm.R_s_n) * jc);
  }
  EXPECT_NEAR(z, -0.75 * m.anode_flux(10.0) / m.spm.D_s_n, 1e-3 * 0.75 * m.anode_flux(10.0) / m.spm.D_s_n);
  x[4] = z;
  m.h(x.data(), I, y);
  EXPECT_NEAR(y[0], v_quasi, 2e-6);  // steady state: the two profiles give the same surface
}

// dv/dt = (u - v)/tau measured as y = v.
struct Lag {
  static constexpr int nx = 1, nu = 1, ny = 1;
  template <class T> void f(const T* x, const double* u, T* dxdt) const { dxdt[0] = u[0] - x[0]; }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0]; }
};

TEST(EKFBlock, RampedOutputIsContinuousAndCostsNoRestart) {
  using Block = control::EKFBlock<Lag>;
  auto run_with = [](Block::OutputHold hold) {
    auto m = std::make_unique<Composite>("m");
    auto& u = m->add<control::Constant>("u", 1.0);
    auto& ekf = m->add<Block>("ekf", Lag{}, Block::Filter::Options{0.5}, Block::Vx(0.0), Block::Mx(1.0), Block::Mx(1e-4),
                              Block::My(1e-2), hold);
    m->connect(u.y, ekf.u(0));
    m->connect(u.y, ekf.y(0));  // measures 1 all along
    SolverOptions o = testing::tight(5.0, 0.05);
    return testing::simulate(std::move(m), o, {"ekf.x0"});
  };
  const auto held = run_with(Block::OutputHold::Zero), ramped = run_with(Block::OutputHold::Ramp);
  EXPECT_GE(held.simulation->stats().reinits, 9);  // one restart per sample
  EXPECT_EQ(ramped.simulation->stats().reinits, 0);
  const auto a = held.column("ekf.x0"), b = ramped.column("ekf.x0");
  const auto& t = held.times();
  // The ramp reaches each estimate one sample after it was made; between samples it interpolates.
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double ts = std::round(t[k] / 0.05);
    if (static_cast<long>(ts) % 10 == 0 && t[k] >= 1.0) {
      const std::size_t back = k - 10;  // the held value one sample earlier (left limit at t - Ts)
      EXPECT_NEAR(b[k], a[back + 9], 1e-9) << "t = " << t[k];
    }
  }
  for (std::size_t k = 1; k < b.size(); ++k) ASSERT_LT(std::abs(b[k] - b[k - 1]), 0.2) << "t = " << t[k];
}

TEST(GaussianNoise, InterpolatedNoiseIsContinuousAndHitsTheSamples) {
  auto build = [](bool interpolate) {
    auto m = std::make_unique<Composite>("m");
    auto& u = m->add<control::Constant>("u", 0.0);
    auto& n = m->add<control::GaussianNoise>("n", 1.0, 0.1, 7, interpolate);
    auto& sink = m->add<control::Integrator>("sink");
    m->connect(u.y, n.u);
    m->connect(n.y, sink.u);
    return m;
  };
  auto held = testing::simulate(build(false), testing::tight(1.0, 0.05), {"n.y"});
  auto ramped = testing::simulate(build(true), testing::tight(1.0, 0.05), {"n.y"});
  EXPECT_EQ(ramped.simulation->stats().reinits, 0);
  const auto& t = ramped.times();
  const auto y = ramped.column("n.y");
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double s = t[k] / 0.1, k0 = std::floor(s + 1e-9), frac = s - k0;
    const double expected = (1 - frac) * control::gaussian_sample(7, static_cast<uint64_t>(k0)) +
                            frac * control::gaussian_sample(7, static_cast<uint64_t>(k0) + 1);
    EXPECT_NEAR(y[k], expected, 1e-9) << "t = " << t[k];
  }
  // Same samples as the held noise at the sample instants (held rows are left limits there).
  EXPECT_NEAR(y[2], control::gaussian_sample(7, 1), 1e-9);
  EXPECT_GE(held.simulation->stats().reinits, 5);
}

}  // namespace
}  // namespace fchps
