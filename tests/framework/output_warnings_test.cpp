// Output warnings (AtomicComponent::check_output, Simulation::warnings()):
// a component checks its own state at every output and reports doubtful
// results by key; the Simulation keeps each (component, key) once, with the
// output time it was first seen at, and asks only components that check.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fchps/framework/recorder.hpp"
#include "support.hpp"

namespace fchps {
namespace {

// x' = -x, x(0) = 1; warns "below_half" once x < 1/2 and "below_tenth" once
// x < 1/10, every time it is asked (the Simulation must drop the repeats),
// and counts how often it was checked.
class Decay : public Atomic<Decay> {
 public:
  explicit Decay(std::string name, bool checks = true) : Atomic(std::move(name)), checks_(checks) {}
  std::string type_name() const override { return "test.Decay"; }
  Var x = variable("x", {.start = 1.0});
  template <class T> void equations(Local<T>& e) const { e[rate] = e.der(x) + e(x); }
  bool checks_outputs() const override { return checks_; }
  void check_output(const Local<double>& e, OutputWarnings& w) const override {
    ++calls;
    if (e(x) < 0.5 && w.wants("below_half")) w.warn("below_half", "x = " + std::to_string(e(x)) + " < 1/2");
    if (e(x) < 0.1) w.warn("below_tenth", "x < 1/10");  // without asking first: still kept once
    if (e(x) < 0.5) ++asked_after_half;
  }
  mutable int calls = 0, asked_after_half = 0;

 private:
  Eq rate = equation("rate");
  bool checks_;
};

TEST(OutputWarnings, EachComponentAndKeyIsKeptOnceAtTheFirstOutputItHolds) {
  Composite root("root");
  auto& a = root.add<Decay>("a");
  auto& quiet = root.add<Decay>("quiet", /*checks=*/false);
  auto& b = root.add<Decay>("b");
  Assembly assembly(root);
  Simulation sim(assembly, testing::tight(3.0, 0.1));  // outputs at 0, 0.1, ..., 3
  sim.run();
  const auto& w = sim.warnings();
  ASSERT_EQ(w.size(), 4u);  // a and b, two keys each, in the order first seen
  // x < 1/2 first at the output t = 0.7 (exp(-0.7) = 0.497), x < 1/10 at t = 2.4 (0.0907).
  EXPECT_EQ(w[0].component, "a");
  EXPECT_EQ(w[0].key, "below_half");
  EXPECT_NEAR(w[0].t, 0.7, 1e-9);
  EXPECT_EQ(w[0].message.rfind("x = 0.49", 0), 0u) << w[0].message;
  EXPECT_EQ(w[1].component, "b");
  EXPECT_EQ(w[1].key, "below_half");
  EXPECT_EQ(w[2].component, "a");
  EXPECT_EQ(w[2].key, "below_tenth");
  EXPECT_NEAR(w[2].t, 2.4, 1e-9);
  EXPECT_EQ(w[3].component, "b");
  // Asked at every output (31), not at every step; the one that does not check never.
  EXPECT_EQ(a.calls, 31);
  EXPECT_EQ(quiet.calls, 0);
  EXPECT_EQ(a.asked_after_half, 24);  // t = 0.7 ... 3.0: repeats were dropped by the Simulation
  EXPECT_EQ(b.calls, 31);
}

TEST(OutputWarnings, NoWarningWhenTheConditionNeverHolds) {
  Composite root("root");
  root.add<Decay>("a");
  Assembly assembly(root);
  Simulation sim(assembly, testing::tight(0.5, 0.1));  // x stays above 1/2
  sim.run();
  EXPECT_TRUE(sim.warnings().empty());
}

}  // namespace
}  // namespace fchps
