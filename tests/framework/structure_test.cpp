// Structural checks before any numerics: each error names what is wrong.
#include <gtest/gtest.h>

#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/framework/solver.hpp"
#include "fchps/framework/structure.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

using namespace electrical;

std::string flatten_error(const Component& model) {
  try {
    Assembly a(model);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(Structure, MissingGroundNamesTheNetwork) {
  Composite rc("rc");
  auto& v = rc.add<ConstantVoltage>("v", 1.0);
  auto& r = rc.add<Resistor>("r", 1.0);
  auto& c = rc.add<Capacitor>("c", 1.0);
  rc.connect(v.p, r.p);
  rc.connect(r.n, c.p);
  rc.connect(c.n, v.n);
  const std::string msg = flatten_error(rc);
  EXPECT_NE(msg.find("no reference potential"), std::string::npos) << msg;
  EXPECT_NE(msg.find("add a Ground"), std::string::npos) << msg;
  for (const char* port : {"v.p", "r.n", "c.n"}) EXPECT_NE(msg.find(port), std::string::npos) << msg;
}

TEST(Structure, TwoVoltageSourcesInParallelAreOverDetermined) {
  Composite m("m");
  auto& v1 = m.add<ConstantVoltage>("v1", 1.0);
  auto& v2 = m.add<ConstantVoltage>("v2", 2.0);
  auto& g = m.add<Ground>("g");
  m.connect(v1.p, v2.p);
  m.connect(v1.n, v2.n);
  m.connect(v1.n, g.p);
  const std::string msg = flatten_error(m);
  EXPECT_NE(msg.find("structurally singular"), std::string::npos) << msg;
  EXPECT_NE(msg.find("over-determine"), std::string::npos) << msg;
  EXPECT_NE(msg.find("voltage"), std::string::npos) << msg;    // a source's voltage equation
  EXPECT_NE(msg.find("not determined"), std::string::npos) << msg;  // how the current splits
  EXPECT_NE(msg.find(".p.i"), std::string::npos) << msg;
}

TEST(Structure, TwoCurrentSourcesInSeriesLeaveTheMidNodeUndetermined) {
  Composite m("m");
  auto& i1 = m.add<ConstantCurrent>("i1", 1.0);
  auto& i2 = m.add<ConstantCurrent>("i2", 1.0);
  auto& g = m.add<Ground>("g");
  m.connect(i1.n, i2.p);
  m.connect(i2.n, i1.p);
  m.connect(i1.p, g.p);
  const std::string msg = flatten_error(m);
  EXPECT_NE(msg.find("not determined"), std::string::npos) << msg;
  EXPECT_NE(msg.find("i1.n.v"), std::string::npos) << msg;
}

// A component whose equation count does not match its unknowns.
class Unbalanced : public Atomic<Unbalanced> {
 public:
  explicit Unbalanced(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.Unbalanced"; }
  Var x = variable("x");
  template <class T> void equations(Local<T>& e) const {
    e[a] = e(x) - 1.0;
    e[b] = e(x) - 2.0;
  }
  Eq a = equation("a"), b = equation("b");
};

TEST(Structure, UnbalancedComponentIsNamed) {
  Composite m("m");
  m.add<Unbalanced>("bad");
  const std::string msg = flatten_error(m);
  EXPECT_NE(msg.find("'bad' (test.Unbalanced) has 2 equations for 1 unknowns"), std::string::npos) << msg;
}

// Balanced by count, but y appears nowhere and x is fixed twice.
class Degenerate : public Atomic<Degenerate> {
 public:
  explicit Degenerate(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.Degenerate"; }
  Var x = variable("x"), y = variable("y");
  template <class T> void equations(Local<T>& e) const {
    e[a] = e(x) - 1.0;
    e[b] = e(x) - 2.0;
  }
  Eq a = equation("a"), b = equation("b");
};

class Forgetful : public Atomic<Forgetful> {
 public:
  explicit Forgetful(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.Forgetful"; }
  Var x = variable("x");
  template <class T> void equations(Local<T>&) const {}  // never sets its residual
  Eq a = equation("a");
};

TEST(Structure, EquationWithoutUnknownsIsNamed) {
  Forgetful f("f");
  try {
    Assembly a(f);
    FAIL() << "expected an error";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("equation 'a'"), std::string::npos) << e.what();
  }
}

// Structurally regular, numerically singular: x + y = 1 and 2x + 2y = 3.
class Singular : public Atomic<Singular> {
 public:
  explicit Singular(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "test.Singular"; }
  Var x = variable("x"), y = variable("y");
  template <class T> void equations(Local<T>& e) const {
    e[a] = e(x) + e(y) - 1.0;
    e[b] = 2.0 * e(x) + 2.0 * e(y) - 3.0;
  }
  Eq a = equation("a"), b = equation("b");
};

TEST(Structure, NumericallySingularSystemNamesTheUnknown) {
  Singular s("s");
  Assembly a(s);  // passes the structural checks
  Simulation sim(a, SolverOptions{});
  try {
    sim.initialize();
    FAIL() << "expected a singular Jacobian";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("singular"), std::string::npos) << msg;
    EXPECT_TRUE(msg.find("'x'") != std::string::npos || msg.find("'y'") != std::string::npos) << msg;
  }
}

TEST(Structure, CapacitorAcrossIdealSourceIsHigherIndexAndReported) {
  // v_C is a state but is fixed by the source: an index-2 DAE. Structurally
  // regular for IDA's matrix, singular for consistent initialisation.
  Composite m("m");
  auto& v = m.add<ConstantVoltage>("v", 1.0);
  auto& c = m.add<Capacitor>("c", 1e-3);
  auto& g = m.add<Ground>("g");
  m.connect(v.p, c.p);
  m.connect(v.n, c.n);
  m.connect(v.n, g.p);
  Assembly a(m);
  Simulation sim(a, SolverOptions{});
  EXPECT_THROW(
      {
        try {
          sim.initialize();
        } catch (const SolverError& e) {
          EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
          throw;
        }
      },
      SolverError);
}

TEST(Structure, UnderAndOverDeterminedPartsAreBothNamed) {
  Degenerate d("d");
  try {
    Assembly a(d);
    FAIL() << "expected an error";
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("structurally singular"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'a'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'b'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("variable y is not determined"), std::string::npos) << msg;
  }
}

// The AD colouring: columns sharing a row never share a colour, and the
// P2D cell's columns need no more than two sweeps of 8 lanes over all its
// rows (natural-order greedy colouring alone took 23 colours, three
// sweeps); without its constant_jacobian rows, one sweep.
TEST(Structure, ColumnColouringIsValidAndTheCellNeedsOneSweep) {
  auto model = build_cell_discharge(1.0, 1.0);
  Assembly a(*model);
  const SparsityPattern& p = a.pattern();
  std::vector<std::vector<int32_t>> rows_of(p.cols);
  for (int64_t c = 0; c < p.cols; ++c)
    for (int64_t k = p.colptr[c]; k < p.colptr[c + 1]; ++k) rows_of[c].push_back(static_cast<int32_t>(p.rowind[k]));
  int32_t count = 0;
  const std::vector<int32_t> color = greedy_column_coloring(static_cast<int>(p.rows), rows_of, &count);
  std::vector<std::vector<int32_t>> cols_of(p.rows);
  for (int64_t c = 0; c < p.cols; ++c)
    for (int32_t r : rows_of[c]) cols_of[r].push_back(static_cast<int32_t>(c));
  std::size_t widest = 0;
  for (const auto& cols : cols_of) {
    widest = std::max(widest, cols.size());
    for (std::size_t i = 0; i < cols.size(); ++i)
      for (std::size_t j = i + 1; j < cols.size(); ++j) ASSERT_NE(color[cols[i]], color[cols[j]]);
  }
  EXPECT_GE(count, static_cast<int32_t>(widest));  // a row's columns all differ
  EXPECT_LE(count, 16);
  EXPECT_LE(a.max_colors(), 8);
  for (const auto& leaf : a.leaves()) EXPECT_LE(leaf.jacobian_sweeps.count(), 1) << leaf.component->name();
}

}  // namespace
}  // namespace fchps
