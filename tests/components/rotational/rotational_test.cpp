// Rotational components: a DC motor spinning up an inertia, torque balance.
#include <gtest/gtest.h>

#include <cmath>

#include "fchps/components/control/sources.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/components/rotational/basic.hpp"
#include "fchps/components/rotational/dc_motor.hpp"
#include "support.hpp"

namespace fchps::rotational {
namespace {

using testing::tight;

// v = R i + k_v w and J dw/dt = eta k_t i - d w: a first-order speed response
//   w(t) = w_inf (1 - exp(-t / tau)),  1/tau = (eta k_t k_v / R + d) / J,  w_inf = eta k_t V / R * tau / J.
TEST(DCMotor, SpinsUpAnInertiaAsTheFirstOrderSolution) {
  const double V = 100, k_t = 0.0153, k_v = 0.0153, R = 0.82, eta = 0.98, J = 5e-5, d = 1e-6;
  auto m = std::make_unique<Composite>("drive");
  auto& source = m->add<electrical::ConstantVoltage>("source", V);
  auto& ground = m->add<electrical::Ground>("ground");
  auto& motor = m->add<DCMotor>("motor", k_t, k_v, R, eta);
  auto& shaft = m->add<Inertia>("shaft", J);
  auto& friction = m->add<Damper>("friction", d);
  m->connect(source.p, motor.p);
  m->connect(motor.n, source.n);
  m->connect(source.n, ground.p);
  m->connect(motor.flange, shaft.flange);
  m->connect(shaft.flange, friction.flange);
  auto run = testing::simulate(std::move(m), tight(1.0, 0.01), {"shaft.w", "motor.i"});
  const double rate = (eta * k_t * k_v / R + d) / J, w_inf = eta * k_t * V / R / (J * rate);
  const auto w = run.column("shaft.w"), i = run.column("motor.i");
  for (std::size_t k = 1; k < w.size(); ++k) {
    const double t = run.times()[k];
    EXPECT_LT(testing::relative_error(w[k], w_inf * (1 - std::exp(-rate * t))), 1e-6) << "t = " << t;
    EXPECT_LT(testing::relative_error(i[k], (V - k_v * w[k]) / R), 1e-9);
  }
  EXPECT_FALSE(run.assembly->unknowns()[run.assembly->find("motor.i")].differential);  // L_a = 0
}

TEST(DCMotor, ArmatureInductanceMakesTheCurrentAState) {
  DCMotor m("m", 0.1, 0.1, 1.0, 1.0, 1e-3);
  const Assembly a = Assembly::isolated(m);
  EXPECT_TRUE(a.unknowns()[a.find("i")].differential);
  EXPECT_THROW(DCMotor("bad", 0.1, 0.1, 1.0, 1.5), ModelError);  // eta > 1
}

TEST(Rotational, TorqueSourceAgainstFixedAndInertia) {
  // 0.2 N m on an inertia of 0.1 kg m2: w = 2 t. A Fixed flange takes the torque of a second source.
  auto m = std::make_unique<Composite>("m");
  auto& torque = m->add<control::Constant>("torque", 0.2);
  auto& source = m->add<TorqueSource>("source");
  auto& body = m->add<Inertia>("body", 0.1);
  auto& source2 = m->add<TorqueSource>("source2");
  auto& wall = m->add<Fixed>("wall");
  m->connect(torque.y, source.tau);
  m->connect(torque.y, source2.tau);
  m->connect(source.flange, body.flange);
  m->connect(source2.flange, wall.flange);
  auto run = testing::simulate(std::move(m), tight(1.0, 0.25), {"body.w", "wall.flange.tau", "wall.flange.w"});
  const auto w = run.column("body.w"), tau = run.column("wall.flange.tau"), w_wall = run.column("wall.flange.w");
  for (std::size_t k = 0; k < w.size(); ++k) {
    EXPECT_NEAR(w[k], 2.0 * run.times()[k], 1e-9);
    EXPECT_NEAR(tau[k], 0.2, 1e-12);  // the wall absorbs the applied torque
    EXPECT_NEAR(w_wall[k], 0.0, 1e-15);
  }
}

}  // namespace
}  // namespace fchps::rotational
