// The control domain's signal blocks as component types (components/library.hpp).
// Blocks that need compiled code (an EKF's model, an LQ design model) are
// offered by the domains that own those models as named variants
// (battery.SocObserver, hybrid.PowerSplitLQR).
#include "fchps/components/control/continuous.hpp"
#include "fchps/components/control/math.hpp"
#include "fchps/components/control/nonlinear.hpp"
#include "fchps/components/control/profiles.hpp"
#include "fchps/components/control/sampled.hpp"
#include "fchps/components/control/sampled_pi.hpp"
#include "fchps/components/control/sources.hpp"
#include "fchps/components/library.hpp"

namespace fchps::control {

namespace {

struct SumArgs {
  std::vector<double> signs{1.0, -1.0};
  std::string unit = "1";
};
struct UnitArgs {  // the output unit of a generic block
  std::string unit = "1";
};
struct TableArgs {
  std::vector<double> x{0.0, 1.0}, y{0.0, 1.0};
};
struct ProfileArgs {
  std::vector<double> time_s{0.0}, values{0.0};
  std::string unit = "1";
};
struct NoiseArgs {
  int seed = 1;
  bool interpolate = false;
};
struct DeviationArgs {
  double reference = 0.0;
};

const Range kAnyValue = Range::closed(-1e15, 1e15);  // a signal value: finite, any unit
const Range kAnyTime = Range::closed(-1e12, 1e12);   // s

}  // namespace

void register_types(ComponentRegistry& r) {
  // One field for every block whose output has a unit; a source's values and a
  // controller's limits are in it too.
  Fields<UnitArgs> output_unit;
  output_unit.text("unit", &UnitArgs::unit, "the unit of the output (W, A, V, s, ...)");
  r.add("control.Constant", "y = k", output_unit,
        [](const std::string& name, const UnitArgs& a) { return std::make_unique<Constant>(name, 0.0, a.unit); },
        {"k"});
  r.add("control.Step", "y = offset before t_step, offset + height from t_step", output_unit,
        [](const std::string& name, const UnitArgs& a) { return std::make_unique<Step>(name, 1.0, 0.0, 0.0, a.unit); },
        {"height", "t_step"});
  r.add("control.Gain", "y = k u", output_unit,
        [](const std::string& name, const UnitArgs& a) { return std::make_unique<Gain>(name, 1.0, a.unit); }, {"k"});
  Fields<SumArgs> sum;
  sum.reals("signs", &SumArgs::signs, "1", Range::closed(-1e6, 1e6), 1, "y = sum of signs[k] u<k>, one input per sign")
      .text("unit", &SumArgs::unit, "the unit of the output y (W, s, ...)");
  r.add("control.Sum", "y = sum_k signs[k] u<k> (inputs u0, u1, ...)", sum,
        [](const std::string& name, const SumArgs& a) { return std::make_unique<Sum>(name, a.signs, a.unit); });
  r.add("control.Product", "y = u1 u2", output_unit,
        [](const std::string& name, const UnitArgs& a) { return std::make_unique<Product>(name, a.unit); });
  r.add("control.Square", "y = u^2", make_as<StaticFunction<Square>>(Square{}));
  Fields<DeviationArgs> deviation;
  deviation.real("reference", &DeviationArgs::reference, "1", kAnyValue, "r in y = (u - r)^2");
  r.add("control.SquaredDeviation", "y = (u - reference)^2", deviation, [](const std::string& name, const DeviationArgs& a) {
    return std::make_unique<StaticFunction<SquaredDeviation>>(name, SquaredDeviation{a.reference});
  });
  Fields<TableArgs> table;
  table.reals("x", &TableArgs::x, "1", kAnyValue, 2, "breakpoints, strictly increasing")
      .reals("y", &TableArgs::y, "1", kAnyValue, 2, "values at the breakpoints");
  r.add("control.Table", "y = table(u), linear between breakpoints, constant beyond", table,
        [](const std::string& name, const TableArgs& a) { return std::make_unique<Table>(name, a.x, a.y); });
  r.add("control.Saturation", "y = u limited to [lo, hi]", make_as<Saturation>(-1.0, 1.0), {"lo", "hi"});
  r.add("control.RateLimiter", "y follows u with limited slopes", make_as<RateLimiter>(1.0, 1.0), {"rising", "falling"});
  r.add("control.Integrator", "dy/dt = k u, y(t0) = y_start", output_unit,
        [](const std::string& name, const UnitArgs& a) { return std::make_unique<Integrator>(name, 1.0, 0.0, a.unit); });
  r.add("control.FirstOrderLag", "T dy/dt = k u - y", make_as<FirstOrderLag>(1.0, 1.0), {"T"});
  r.add("control.PI", "PI controller u = Kp e + I, dI/dt = Ki e, limited with anti-windup (inputs reference, measurement)",
        make_as<PI>(1.0, 1.0, -1.0, 1.0), {"Kp", "Ki", "u_min", "u_max"});
  r.add("control.ZeroOrderHold", "y = u at the last sample instant", make_as<ZeroOrderHold>(1.0), {"Ts"});
  Fields<NoiseArgs> noise;
  noise.integer("seed", &NoiseArgs::seed, 0, 2147483647L, "seed of the random stream")
      .flag("interpolate", &NoiseArgs::interpolate, "move linearly between samples (no solver restarts)");
  r.add("control.GaussianNoise", "y = u + n, n ~ N(0, sigma^2) drawn every Ts", noise,
        [](const std::string& name, const NoiseArgs& a) {
          return std::make_unique<GaussianNoise>(name, 0.0, 1.0, static_cast<uint64_t>(a.seed), a.interpolate);
        },
        {"sigma", "Ts"});
  r.add("control.SignalRecorder", "keeps u at every sample (for tests and studies)", make_as<SignalRecorder>(1.0), {"Ts"});
  Fields<ProfileArgs> profile;
  profile.reals("time_s", &ProfileArgs::time_s, "s", kAnyTime, 1, "breakpoints, strictly increasing")
      .reals("values", &ProfileArgs::values, "1", kAnyValue, 1, "value from each breakpoint on")
      .text("unit", &ProfileArgs::unit, "the unit of the values (W, A, ...)");
  r.add("control.PiecewiseConstant", "y = values[k] from time_s[k]; values[0] before", profile,
        [](const std::string& name, const ProfileArgs& a) {
          return std::make_unique<PiecewiseConstant>(name, a.time_s, a.values, a.unit);
        });
  r.add("control.PiecewiseLinear", "y linear between (time_s[k], values[k]), constant outside", profile,
        [](const std::string& name, const ProfileArgs& a) {
          return std::make_unique<PiecewiseLinear>(name, a.time_s, a.values, a.unit);
        });
  r.add("control.SampledPI", "discrete PI sampled every Ts (inputs reference, measurement)", output_unit,
        [](const std::string& name, const UnitArgs& a) {
          return std::make_unique<SampledPI>(name, 1.0, 1.0, 1.0, -1.0, 1.0, a.unit);
        },
        {"Kp", "Ki", "Ts", "u_min", "u_max"});
}

}  // namespace fchps::control
