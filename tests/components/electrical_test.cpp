// Electrical components: each residual is its constitutive law.
#include <gtest/gtest.h>

#include "components/electrical/basic.hpp"
#include "components/electrical/sensors.hpp"
#include "components/electrical/sources.hpp"
#include <cmath>
#include <map>

#include "framework/assembly.hpp"

namespace fchps::electrical {
namespace {

// Residuals of one component at given local values (by local variable name).
std::vector<double> residuals(const AtomicComponent& c, const std::map<std::string, double>& x,
                              const std::map<std::string, double>& xp = {}) {
  const Assembly a = Assembly::isolated(c);
  std::vector<double> y(a.size(), 0.0), yp(a.size(), 0.0), r(a.equation_count());
  for (const auto& [name, v] : x) y.at(a.find(name)) = v;
  for (const auto& [name, v] : xp) yp.at(a.find(name)) = v;
  a.residual(0.0, y.data(), yp.data(), r.data());
  return r;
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

#include "components/electrical/diode.hpp"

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
