// Control blocks: outputs and discrete updates.
#include <gtest/gtest.h>

#include "components/control/sampled_pi.hpp"
#include "components/control/sources.hpp"
#include "framework/assembly.hpp"

namespace fchps::control {
namespace {

TEST(Step, OutputFollowsItsDiscreteState) {
  Step s("s", 2.0, 0.5, 1.0);
  Assembly a = Assembly::isolated(s);
  std::vector<double> y(a.size(), 1.0), yp(a.size(), 0.0), r(1);
  a.residual(0.0, y.data(), yp.data(), r.data());
  EXPECT_DOUBLE_EQ(r[0], 0.0);  // offset 1 before the step
  EXPECT_EQ(s.time_events(0.0, 1.0), std::vector<double>{0.5});
  std::vector<int32_t> global{0};
  EventContext ctx(0.5, EventKind::Time, 0, y.data(), yp.data(), a.discrete().data(), global.data());
  s.on_event(ctx);
  a.residual(0.5, y.data(), yp.data(), r.data());
  EXPECT_DOUBLE_EQ(r[0], 1.0 - 3.0);  // offset + height = 3
}

TEST(SampledPI, UpdateWithLimitsAndAntiWindup) {
  SampledPI pi("pi", 2.0, 10.0, 0.1, -1.0, 5.0);
  Assembly a = Assembly::isolated(pi);
  const int ref = a.find("reference"), meas = a.find("measurement");
  std::vector<double> y(a.size(), 0.0), yp(a.size(), 0.0);
  auto sample = [&](double r, double m) {
    y[ref] = r;
    y[meas] = m;
    std::vector<int32_t> global(a.size());
    for (int k = 0; k < a.size(); ++k) global[k] = k;
    EventContext ctx(0.0, EventKind::Sample, 0, y.data(), yp.data(), a.discrete().data(), global.data());
    pi.on_event(ctx);
    return std::pair(a.discrete()[0], a.discrete()[1]);  // (integral, held output)
  };
  auto [i1, u1] = sample(1.0, 0.5);  // e = 0.5: I = 0.05, u = 1 + 0.5 = 1.5
  EXPECT_DOUBLE_EQ(i1, 0.05);
  EXPECT_DOUBLE_EQ(u1, 1.5);
  auto [i2, u2] = sample(4.0, 0.0);  // e = 4: u = 8 + 10 * 0.45 > 5: clamp, keep I
  EXPECT_DOUBLE_EQ(i2, 0.05);
  EXPECT_DOUBLE_EQ(u2, 5.0);
  auto [i3, u3] = sample(0.0, 0.25);  // e = -0.25 leaves saturation: integrate again
  EXPECT_DOUBLE_EQ(i3, 0.025);
  EXPECT_DOUBLE_EQ(u3, -0.5 + 0.25);
  auto [i4, u4] = sample(0.0, 2.0);  // e = -2 drives below u_min: clamp, keep I
  EXPECT_DOUBLE_EQ(i4, 0.025);
  EXPECT_DOUBLE_EQ(u4, -1.0);
  EXPECT_THROW(SampledPI("bad", 1, 1, 0.1, 2.0, 1.0), ModelError);
  EXPECT_THROW(SampledPI("bad", 1, 1, -0.1, 0.0, 1.0), ModelError);
}

TEST(Constant, HoldsItsValue) {
  Constant k("k", 3.5);
  Assembly a = Assembly::isolated(k);
  std::vector<double> y{3.5}, yp{0.0}, r(1);
  a.residual(0.0, y.data(), yp.data(), r.data());
  EXPECT_DOUBLE_EQ(r[0], 0.0);
}

}  // namespace
}  // namespace fchps::control
