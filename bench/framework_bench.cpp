// Framework costs: residual, AD Jacobian and coloured-FD Jacobian per call,
// and whole runs, for the example circuits and the 2-D heat DAE at sizes
// up to 3 600 unknowns. Figures only: the issue tracker's goals live in
// bench/README.md, never in tests.
#include <benchmark/benchmark.h>

#include "components/reference/heat2d.hpp"
#include "framework/recorder.hpp"
#include "systems/scenarios.hpp"

namespace fchps {
namespace {

std::unique_ptr<Component> model_for(int which) {
  if (which == 0) return build_rlc_step();
  return std::make_unique<reference::Heat2D>("heat", which);
}

struct Bench {
  std::unique_ptr<Component> model;
  std::unique_ptr<Assembly> a;
  std::vector<double> y, yp, r, ones, cj, values;
  explicit Bench(int which) : model(model_for(which)), a(std::make_unique<Assembly>(*model)) {
    const int n = a->size();
    y.resize(n);
    yp.resize(n);
    a->start_values(y.data(), yp.data());
    r.resize(n);
    ones.assign(n, 1.0);
    cj.assign(n, 25.0);
    values.resize(a->pattern().nnz());
  }
  void label(benchmark::State& s) const {
    s.counters["unknowns"] = a->size();
    s.counters["nnz"] = static_cast<double>(a->pattern().nnz());
    s.counters["sweeps"] = a->total_sweeps();
  }
};

// Arg 0: the RLC circuit; Arg m > 0: Heat2D on an m x m grid.
void BM_Residual(benchmark::State& state) {
  Bench b(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    b.a->residual(0.0, b.y.data(), b.yp.data(), b.r.data());
    benchmark::DoNotOptimize(b.r.data());
  }
  b.label(state);
}
void BM_JacobianAD(benchmark::State& state) {
  Bench b(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    b.a->jacobian(0.0, b.y.data(), b.yp.data(), b.ones.data(), b.cj.data(), b.values.data());
    benchmark::DoNotOptimize(b.values.data());
  }
  b.label(state);
}
void BM_JacobianColoredFD(benchmark::State& state) {
  Bench b(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    b.a->jacobian_fd(0.0, b.y.data(), b.yp.data(), b.ones.data(), b.cj.data(), b.values.data(), false);
    benchmark::DoNotOptimize(b.values.data());
  }
  b.label(state);
}
void BM_Run(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  SolverStats last;
  for (auto _ : state) {
    auto model = model_for(which);
    Assembly a(*model);
    SolverOptions o = which == 0 ? find_scenario("rlc").options : find_scenario("heat2d").options;
    Simulation sim(a, o);
    sim.run();
    last = sim.stats();
  }
  state.counters["steps"] = static_cast<double>(last.steps);
  state.counters["jacobians"] = static_cast<double>(last.jacobian_evals);
  state.counters["residual_share"] = last.residual_time_s / last.wall_time_s;
  state.counters["jacobian_share"] = last.jacobian_time_s / last.wall_time_s;
  state.counters["klu_share"] = last.linear_setup_time_s / last.wall_time_s;
}

BENCHMARK(BM_Residual)->Arg(0)->Arg(10)->Arg(40)->Arg(60);
BENCHMARK(BM_JacobianAD)->Arg(0)->Arg(10)->Arg(40)->Arg(60);
BENCHMARK(BM_JacobianColoredFD)->Arg(0)->Arg(10)->Arg(40)->Arg(60);
BENCHMARK(BM_Run)->Arg(0)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fchps

BENCHMARK_MAIN();
