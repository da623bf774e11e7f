// Electrical components: each residual is its constitutive law.
#include <gtest/gtest.h>

#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sensors.hpp"
#include "fchps/components/electrical/sources.hpp"
#include <cmath>
#include <map>

#include "fchps/framework/assembly.hpp"
#include "support.hpp"

namespace fchps::electrical {
namespace {

std::vector<double> residuals(const AtomicComponent& c, const std::map<std::string, double>& x,
                              const std::map<std::string, double>& xp = {}) {
  return testing::local_residuals(c, x, xp);
}

TEST(Resistor, OhmsLaw) {
  Resistor r("r", 4.0);
  // 2 A through 4 Ohm: 8 V drop.
  auto res = residuals(r, {{"p.v", 10.0}, {"n.v", 2.0}, {"p.i", 2.0}, {"n.i", -2.0}});
  for (double v : res) EXPECT_DOUBLE_EQ(v, 0.0);
  res = residuals(r, {{"p.v", 10.0}, {"n.v", 2.0}, {"p.i", 1.0}, {"n.i", -1.0}});
  EXPECT_DOUBLE_EQ(res[1], 4.0);  // 8 V - 4 Ohm * 1 A
  EXPECT_THROW(Resistor("bad", -1.0), ModelError);
}

TEST(Capacitor, ChargeBalance) {
  Capacitor c("c", 2e-3, 1.5);
  // i = C dv/dt: 2 mF at 500 V/s takes 1 A.
  const auto res = residuals(c, {{"p.v", 3.0}, {"n.v", 1.0}, {"v", 2.0}, {"p.i", 1.0}, {"n.i", -1.0}}, {{"v", 500.0}});
  for (double v : res) EXPECT_NEAR(v, 0.0, 1e-15);
  // The start value comes from the parameter.
  const Assembly a = Assembly::isolated(c);
  std::vector<double> y(a.size()), yp(a.size());
  a.start_values(y.data(), yp.data());
  EXPECT_DOUBLE_EQ(y[a.find("v")], 1.5);
  EXPECT_TRUE(a.unknowns()[a.find("v")].differential);
  EXPECT_THROW(Capacitor("bad", 0.0), ModelError);
}

TEST(Inductor, FluxLaw) {
  Inductor l("l", 0.1, 0.0);
  // v = L di/dt: 0.1 H at 20 A/s needs 2 V.
  const auto res = residuals(l, {{"p.v", 2.0}, {"n.v", 0.0}, {"i", 3.0}, {"p.i", 3.0}, {"n.i", -3.0}}, {{"i", 20.0}});
  for (double v : res) EXPECT_NEAR(v, 0.0, 1e-15);
}

TEST(Sources, VoltageAndCurrent) {
  ConstantVoltage v("v", 12.0);
  auto res = residuals(v, {{"p.v", 12.5}, {"n.v", 0.5}, {"p.i", 3.0}, {"n.i", -3.0}});
  for (double r : res) EXPECT_DOUBLE_EQ(r, 0.0);
  ConstantCurrent i("i", 2.0);
  res = residuals(i, {{"p.i", 2.0}, {"n.i", -2.0}, {"p.v", 7.0}});
  for (double r : res) EXPECT_DOUBLE_EQ(r, 0.0);
}

TEST(Sensors, ReadWithoutDisturbing) {
  VoltageSensor vs("vs");
  auto res = residuals(vs, {{"p.v", 5.0}, {"n.v", 1.0}, {"v", 4.0}});
  for (double r : res) EXPECT_DOUBLE_EQ(r, 0.0);  // and p.i = n.i = 0
  CurrentSensor cs("cs");
  res = residuals(cs, {{"p.v", 5.0}, {"n.v", 5.0}, {"p.i", 0.3}, {"n.i", -0.3}, {"i", 0.3}});
  for (double r : res) EXPECT_DOUBLE_EQ(r, 0.0);
}

TEST(Ground, IsTheReference) {
  Ground g("g");
  EXPECT_TRUE(g.p.is_reference());
  const auto res = residuals(g, {{"p.v", 0.25}});
  EXPECT_DOUBLE_EQ(res[0], 0.25);
}

}  // namespace
}  // namespace fchps::electrical

#include "fchps/components/electrical/diode.hpp"

namespace fchps::electrical {
namespace {

TEST(Diode, ShockleyLaw) {
  Diode d("d", 1e-12, 0.025);
  const double v = 0.6, i = 1e-12 * (std::exp(v / 0.025) - 1.0);
  auto res = residuals(d, {{"p.v", v}, {"n.v", 0.0}, {"p.i", i}, {"n.i", -i}});
  EXPECT_NEAR(res[1], 0.0, 1e-12 * i);
  // Reverse bias: the current saturates at -Is.
  res = residuals(d, {{"p.v", -1.0}, {"n.v", 0.0}, {"p.i", -1e-12}, {"n.i", 1e-12}});
  EXPECT_NEAR(res[1], 0.0, 1e-20);
}

}  // namespace
}  // namespace fchps::electrical

#include "fchps/components/control/profiles.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/components/electrical/dcdc_converter.hpp"
#include "fchps/components/electrical/power_load.hpp"
#include "support.hpp"

namespace fchps::electrical {
namespace {

using testing::tight;

// Input source V_in, duty D fixed, resistor R at the output:
// L dI/dt = D V_in - R I  ->  I = D V_in / R (1 - exp(-R t / L)), i_in = D I.
TEST(DCDCConverter, AveragedModelIntoAResistor) {
  const double V_in = 250, D = 0.4, R = 2.0, L = 1e-3;
  auto m = std::make_unique<Composite>("m");
  auto& stack = m->add<ConstantVoltage>("stack", V_in);
  auto& duty = m->add<control::Constant>("duty", D);
  auto& conv = m->add<DCDCConverter>("conv", L);
  auto& load = m->add<Resistor>("load", R);
  auto& ground = m->add<Ground>("ground");
  m->connect(stack.p, conv.in_p);
  m->connect(conv.in_n, stack.n);
  m->connect(conv.out_p, load.p);
  m->connect(load.n, conv.out_n);
  m->connect(stack.n, ground.p);
  m->connect(conv.out_n, ground.p);
  m->connect(duty.y, conv.D);
  auto run = testing::simulate(std::move(m), tight(5e-3, 1e-4), {"conv.I_conv", "conv.in_p.i", "load.p.v", "load.p.i"});
  const auto I = run.column("conv.I_conv"), i_in = run.column("conv.in_p.i"), v_out = run.column("load.p.v");
  for (std::size_t k = 1; k < I.size(); ++k) {
    const double t = run.times()[k];
    const double I_ref = D * V_in / R * (1 - std::exp(-R * t / L));
    EXPECT_LT(testing::relative_error(I[k], I_ref), 1e-6) << "t = " << t;
    EXPECT_NEAR(i_in[k], D * I[k], 1e-9 * I[k]);  // eq. (14)
    // Lossless: power in = power out + d/dt (L I^2 / 2) = R I^2 + I (D V_in - R I).
    EXPECT_NEAR(V_in * i_in[k], v_out[k] * I[k] + I[k] * (D * V_in - v_out[k]), 1e-9 * V_in * i_in[k]);
  }
}

// A source V with series R feeding P: v = (V + sqrt(V^2 - 4 R P)) / 2.
TEST(PowerLoad, DrawsItsPowerAndStopsWhenTheVoltageCollapses) {
  const double V = 100, R = 1.0;
  auto build = [&] {
    auto m = std::make_unique<Composite>("m");
    auto& source = m->add<ConstantVoltage>("source", V);
    auto& r = m->add<Resistor>("r", R);
    auto& load = m->add<PowerLoad>("load", 60.0);
    auto& ground = m->add<Ground>("ground");
    m->connect(source.p, r.p);
    m->connect(r.n, load.p);
    m->connect(load.n, source.n);
    m->connect(source.n, ground.p);
    return std::pair{std::move(m), &load};
  };
  {
    auto [m, load] = build();
    auto& p = m->add<control::Constant>("p", 1500.0, "W");
    m->connect(p.y, load->P);
    auto run = testing::simulate(std::move(m), tight(1.0, 0.5), {"load.p.v", "load.p.i"});
    const double v_ref = (V + std::sqrt(V * V - 4 * R * 1500.0)) / 2;
    for (double v : run.column("load.p.v")) EXPECT_NEAR(v, v_ref, 1e-9);
    for (double i : run.column("load.p.i")) EXPECT_NEAR(i, 1500.0 / v_ref, 1e-9);
  }
  {
    // Ramp the demand past the source's maximum V^2 / 4R = 2500 W: below v_min = 60 V the run stops, named.
    auto [m, load] = build();
    auto& p = m->add<control::PiecewiseLinear>(
        "p", std::vector<double>{0.0, 1.0}, std::vector<double>{1000.0, 3000.0}, "W");
    m->connect(p.y, load->P);
    try {
      testing::simulate(std::move(m), tight(1.0, 0.01), {"load.p.v"});
      FAIL() << "expected the collapse to stop the run";
    } catch (const SolverError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("power load 'load'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("collapsed below v_min = 60"), std::string::npos) << msg;
      // v = 60 V at P = v (V - v) / R = 2400 W, reached at t = 0.7 s on the ramp.
      EXPECT_NEAR(e.time, 0.7, 1e-6);
    }
  }
}

}  // namespace
}  // namespace fchps::electrical

namespace fchps::electrical {
namespace {

// A signal-driven current source into a resistor: v = R i, following the signal's step.
TEST(SignalCurrent, DrivesItsInputIntoTheNetwork) {
  auto m = std::make_unique<Composite>("m");
  auto& step = m->add<control::Step>("step", 2.0, 0.5, 1.0, "A");
  auto& source = m->add<SignalCurrent>("source");
  auto& r = m->add<Resistor>("r", 3.0);
  auto& g = m->add<Ground>("g");
  m->connect(step.y, source.i);
  // Current leaves the source at n into r.p, returns through r.n to the source's p.
  m->connect(source.n, r.p);
  m->connect(r.n, source.p);
  m->connect(r.n, g.p);
  auto run = testing::simulate(std::move(m), tight(1.0, 0.25), {"r.p.v", "r.p.i"});
  const auto v = run.column("r.p.v");
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double i = run.times()[k] <= 0.5 ? 1.0 : 3.0;  // offset 1 A, +2 A at 0.5 s (left limit at 0.5)
    EXPECT_NEAR(v[k], 3.0 * i, 1e-9) << "t = " << run.times()[k];
  }
}

}  // namespace
}  // namespace fchps::electrical

#include <random>

#include "fchps/components/electrical/one_port.hpp"

namespace fchps::electrical {
namespace {

// The same nonlinear two-pin law written by hand and through OnePort: a
// charge-storing resistor, C dv/dt = i - v^2 / R, with an internal voltage.
class HandWrittenTwoPin : public Atomic<HandWrittenTwoPin> {
 public:
  explicit HandWrittenTwoPin(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.HandWrittenTwoPin"; }
  Pin p{*this, "p"}, n{*this, "n"};
  Var v = variable("v", {.unit = "V"});
  template <class T> void equations(Local<T>& e) const {
    e[current_balance] = e(p.i) + e(n.i);
    e[voltage] = e(v) - (e(p.v) - e(n.v));
    e[law] = 2.0 * e.der(v) - (e(p.i) - e(v) * e(v) / 3.0);
  }

 private:
  Eq current_balance = equation("current_balance"), voltage = equation("voltage"), law = equation("law");
};

class OnePortTwoPin : public OnePort<OnePortTwoPin> {
 public:
  explicit OnePortTwoPin(std::string name) : OnePort(std::move(name)) {}
  std::string type_name() const override { return "test.OnePortTwoPin"; }
  Var v = variable("v", {.unit = "V"});
  template <class T> void equations(Local<T>& e) const {
    e[voltage] = e(v) - across(e);
    e[law] = 2.0 * e.der(v) - (through(e) - e(v) * e(v) / 3.0);
  }

 private:
  Eq voltage = equation("voltage"), law = equation("law");
};

TEST(OnePort, EqualsTheHandWrittenComponent) {
  HandWrittenTwoPin hand("c");
  OnePortTwoPin mixin("c");
  ASSERT_EQ(mixin.ports().size(), 2u);
  EXPECT_EQ(mixin.ports()[0]->name(), "p");
  EXPECT_EQ(mixin.ports()[1]->name(), "n");
  ASSERT_EQ(mixin.variable_count(), hand.variable_count());
  for (int k = 0; k < hand.variable_count(); ++k) EXPECT_EQ(mixin.variables()[k].name, hand.variables()[k].name);
  EXPECT_EQ(mixin.equation_names(), hand.equation_names());

  Assembly a = Assembly::isolated(hand), b = Assembly::isolated(mixin);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.equation_count(), b.equation_count());
  EXPECT_EQ(a.pattern().colptr, b.pattern().colptr);
  EXPECT_EQ(a.pattern().rowind, b.pattern().rowind);
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<double> y(a.size()), yp(a.size()), ca(a.size(), 1.0), cb(a.size(), 37.5);
    for (auto& x : y) x = u(rng);
    for (auto& x : yp) x = u(rng);
    std::vector<double> ra(a.equation_count()), rb(b.equation_count());
    a.residual(0.3, y.data(), yp.data(), ra.data());
    b.residual(0.3, y.data(), yp.data(), rb.data());
    EXPECT_EQ(ra, rb);  // bit for bit
    std::vector<double> ja(a.pattern().nnz()), jb(b.pattern().nnz());
    a.jacobian(0.3, y.data(), yp.data(), ca.data(), cb.data(), ja.data());
    b.jacobian(0.3, y.data(), yp.data(), ca.data(), cb.data(), jb.data());
    EXPECT_EQ(ja, jb);
  }
  // The balance is the base's: a current entering p that does not leave n shows in it.
  std::vector<double> y(b.size(), 0.0), yp(b.size(), 0.0), r(b.equation_count());
  y[1] = 1.5;  // p.i (pins first: p.v, p.i, n.v, n.i)
  b.residual(0.0, y.data(), yp.data(), r.data());
  EXPECT_EQ(r[0], 1.5);
}

// The library's resistor, written with OnePort, keeps its hand-written Jacobian equal to AD.
TEST(OnePort, ResistorHandJacobianEqualsAD) {
  Resistor r("r", 4.0);
  Assembly a = Assembly::isolated(r);
  std::vector<double> y = {1.0, 2.0, -0.5, -2.0}, yp(4, 0.0), ca(4, 1.0), cb(4, 37.5);
  std::vector<double> ad(a.pattern().nnz()), hand(a.pattern().nnz());
  a.use_hand_jacobians(false);
  a.jacobian(0.0, y.data(), yp.data(), ca.data(), cb.data(), ad.data());
  a.use_hand_jacobians(true);
  a.jacobian(0.0, y.data(), yp.data(), ca.data(), cb.data(), hand.data());
  EXPECT_EQ(hand, ad);
}

}  // namespace
}  // namespace fchps::electrical
