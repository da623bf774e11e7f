// Modelling concepts: parameters by path, connection sets, naming.
#include <gtest/gtest.h>

#include "fchps/components/control/math.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/power_load.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/components/fuelcell/fuel_cell_system.hpp"
#include "fchps/framework/assembly.hpp"
#include "fchps/framework/connectivity.hpp"
#include "fchps/systems/circuits.hpp"

namespace fchps {
namespace {

using namespace electrical;

TEST(Parameters, SetByPathAndValidated) {
  auto rc = build_rc_charge();
  rc->set_parameter("r.R", 2200.0);
  EXPECT_DOUBLE_EQ(rc->parameter("r.R")(), 2200.0);
  try {
    rc->set_parameter("c.C", -1e-3);
    FAIL();
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'c.C_F'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("must be > 0"), std::string::npos) << msg;
  }
  EXPECT_DOUBLE_EQ(rc->parameter("c.C")(), 1e-3);  // a refused value leaves the old one
}

TEST(Parameters, UnknownNameListsCloseMatches) {
  auto rc = build_rc_charge();
  try {
    rc->parameter("r.Rr");
    FAIL();
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("unknown parameter 'r.Rr'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean r.R"), std::string::npos) << msg;
  }
}

TEST(Connections, AcrossVariablesMergeAndFlowsSumToZero) {
  auto rc = build_rc_charge();
  Assembly a(*rc);
  // r.n and c.p are one node: one unknown under two names.
  EXPECT_GE(a.find("r.n.v"), 0);
  EXPECT_EQ(a.find("r.n.v"), a.find("c.p.v"));
  // Currents stay one unknown per port.
  EXPECT_NE(a.find("r.n.i"), a.find("c.p.i"));
  // 4 nodes (source.p/r.p, r.n/c.p, c.n/source.n/ground.p) -> 3 potentials,
  // 7 port currents, 1 capacitor voltage.
  EXPECT_EQ(a.size(), 3 + 7 + 1);
  EXPECT_EQ(a.differential_count(), 1);
  // The flow rows sum exactly the currents of each node.
  std::vector<double> y(a.size(), 0.0), yp(a.size(), 0.0), r(a.size());
  y[a.find("r.n.i")] = 0.25;
  y[a.find("c.p.i")] = -0.25;
  a.residual(0.0, y.data(), yp.data(), r.data());
  const auto& names = a.equation_names();
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k].find("flow balance {r.n.i") != std::string::npos) {
      EXPECT_DOUBLE_EQ(r[k], 0.0);
    }
}

TEST(Connections, ConnectingDifferentDomainsIsRefused) {
  Composite m("m");
  auto& r = m.add<Resistor>("r", 1.0);
  auto& k = m.add<control::Constant>("k", 1.0);
  try {
    m.connect(r.p, k.y);
    FAIL();
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'r.p' (electrical)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'k.y' (signal)"), std::string::npos) << msg;
  }
}

TEST(Connections, UnconnectedInputIsAnError) {
  Composite m("m");
  auto& v = m.add<SignalVoltage>("source");
  auto& g = m.add<Ground>("g");
  auto& r = m.add<Resistor>("r", 1.0);
  m.connect(v.p, r.p);
  m.connect(r.n, v.n);
  m.connect(v.n, g.p);
  try {
    Assembly a(m);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("signal input 'source.v' of electrical.SignalVoltage is driven by no output"), std::string::npos) << e.what();
  }
}

// A block whose input declares the unit it expects: y = u, in amperes.
class AmpereBlock : public Atomic<AmpereBlock> {
 public:
  explicit AmpereBlock(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.AmpereBlock"; }
  RealInput u{*this, "u", "A"};
  RealOutput y{*this, "y", {.unit = "A"}};
  template <class T> void equations(Local<T>& e) const { e[out] = e(y.y) - e(u.u); }

 private:
  Eq out = equation("out");
};

// source (a gain with an output unit) -> ctrl (an input in A) -> a gain with an unspecified input.
std::unique_ptr<Composite> signal_chain(const std::string& source_unit) {
  auto m = std::make_unique<Composite>("m");
  auto& k = m->add<control::Constant>("k", 2.0);
  auto& source = m->add<control::Gain>("source", 1.5, source_unit);
  auto& ctrl = m->add<AmpereBlock>("ctrl");
  auto& sink = m->add<control::Gain>("sink", 1.0);
  m->connect(k.y, source.u);  // "1" into an unspecified input
  m->connect(source.y, ctrl.u);
  m->connect(ctrl.y, sink.u);  // "A" into an unspecified input
  return m;
}

TEST(Connections, SignalUnitsMustMatchWhereTheInputDeclaresOne) {
  auto m = signal_chain("W");
  try {
    Assembly a(*m);
    FAIL() << "a W signal drove an A input";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("signal 'source.y' [W] drives 'ctrl.u' [A]: units differ"), std::string::npos)
        << e.what();
  }
  const auto problems = connection_problems(*m);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].port->path(), "ctrl.u");

  // Equal units connect, and unspecified inputs take any unit.
  auto ok = signal_chain("A");
  EXPECT_TRUE(connection_problems(*ok).empty());
  Assembly a(*ok);
  bool found = false;
  for (const auto& u : a.unknowns())
    if (u.name == "source.y") {
      found = true;
      EXPECT_EQ(u.unit, "A");  // the gain's output carries the unit it was given
    }
  EXPECT_TRUE(found);
  // A dimensionless signal is a declared unit too: "1" does not drive an A input.
  EXPECT_THROW(Assembly(*signal_chain("1")), ModelError);
}

// The electrical elements driven by a signal declare its unit: a power load
// takes W, a signal current source A, a signal voltage source V; a source
// with another unit (or none) is refused naming both ends.
TEST(Connections, SignalDrivenElectricalInputsDeclareTheirUnits) {
  auto circuit = [](const std::string& unit) {
    auto m = std::make_unique<Composite>("m");
    auto& k = m->add<control::Constant>("k", 2.0, unit);
    auto& source = m->add<SignalCurrent>("source");
    auto& r = m->add<Resistor>("r", 3.0);
    auto& g = m->add<Ground>("g");
    m->connect(k.y, source.i);
    m->connect(source.n, r.p);
    m->connect(r.n, source.p);
    m->connect(r.n, g.p);
    return m;
  };
  EXPECT_TRUE(connection_problems(*circuit("A")).empty());
  for (const std::string unit : {"1", "V", "W"}) {
    const auto problems = connection_problems(*circuit(unit));
    ASSERT_EQ(problems.size(), 1u) << unit;
    EXPECT_NE(problems[0].message.find("signal 'k.y' [" + unit + "] drives 'source.i' [A]: units differ"),
              std::string::npos)
        << problems[0].message;
  }
  PowerLoad load("load");
  SignalVoltage voltage("voltage");
  EXPECT_EQ(load.P.unit(), "W");
  EXPECT_EQ(voltage.v.unit(), "V");
  // The constant's value takes its unit too: its key is k_A.
  EXPECT_EQ(circuit("A")->parameter("k.k").key_path(), "k.k_A");
}

TEST(Connections, FuelCellPowersAreWatts) {
  fuelcell::FuelCellSystem fc("fc");
  for (const char* name : {"P_cm", "P_net", "P_st"}) {
    const auto* out = dynamic_cast<const RealOutput*>(&fc.port(name));
    ASSERT_NE(out, nullptr) << name;
    EXPECT_EQ(out->unit(), "W") << name;
  }
}

TEST(Connections, UnconnectedPinIsNamedUnlessLeftOpenOnPurpose) {
  // A resistor hanging from a grounded source by one pin: a pin connected to
  // nothing is a mistake the Assembly names, before anything is solved ...
  Composite m("m");
  auto& v = m.add<ConstantVoltage>("v", 5.0);
  auto& r = m.add<Resistor>("r", 10.0);
  auto& g = m.add<Ground>("g");
  m.connect(v.p, r.p);
  m.connect(v.n, g.p);
  try {
    Assembly unconnected(m);
    ADD_FAILURE() << "a dangling pin was accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("electrical port 'r.n' of electrical.Resistor is connected to nothing"),
              std::string::npos)
        << e.what();
  }
  // ... unless it is left open on purpose: its current is then zero and both
  // pins sit at the source potential.
  m.leave_open(r.n);
  Assembly a(m);
  std::vector<double> y(a.size(), 0.0), yp(a.size(), 0.0), r0(a.size());
  y[a.find("v.p.v")] = 5.0;
  y[a.find("r.n.v")] = 5.0;
  a.residual(0.0, y.data(), yp.data(), r0.data());
  for (double value : r0) EXPECT_DOUBLE_EQ(value, 0.0);  // the zero-current state solves the model
  bool named = false;
  for (const auto& n : a.equation_names()) named = named || n.find("port r.n unconnected") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Composites, ExposedPortsConnectAcrossLevels) {
  // A composite "divider" exposing its top and bottom pins, used inside a system.
  struct Divider : Composite {
    explicit Divider(std::string name) : Composite(std::move(name)) {
      auto& r1 = add<Resistor>("r1", 1.0);
      auto& r2 = add<Resistor>("r2", 3.0);
      connect(r1.n, r2.p);
      expose(r1.p, "top");
      expose(r2.n, "bottom");
    }
  };
  Composite m("m");
  auto& v = m.add<ConstantVoltage>("v", 4.0);
  auto& d = m.add<Divider>("div");
  auto& g = m.add<Ground>("g");
  m.connect(v.p, d.port("top"));
  m.connect(d.port("bottom"), v.n);
  m.connect(v.n, g.p);
  Assembly a(m);
  EXPECT_EQ(a.find("div.r1.p.v"), a.find("v.p.v"));
  EXPECT_DOUBLE_EQ(m.parameter("div.r2.R")(), 3.0);
  EXPECT_THROW(d.port("middle"), ModelError);
}

}  // namespace
}  // namespace fchps
