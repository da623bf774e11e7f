// Benchmark 6 of issue 8, the abstraction cost: the default 300-state P2D
// cell as assembled from components (Assembly: 443 unknowns, AD Jacobian,
// Simulation driver) against the same discretisation written flat by hand
// (flat_p2d.hpp: 436 unknowns, analytic Jacobian, IDA + KLU driven
// directly). scripts/bench_report.py prints the ratios assembled / flat.
// Same tolerances (rtol 1e-6, atol 1e-8 x nominal), same AMD ordering, same
// root functions, outputs every 30 s, to the 2.8 V cut-off.
#include <benchmark/benchmark.h>

#include <chrono>

#include "fchps/app/run.hpp"
#include "bench/flat_p2d.hpp"
#include "fchps/framework/solver.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

// Arg: 0 assembled residual, 1 flat residual, 2 assembled AD Jacobian (cj = 25),
// 3 flat Jacobian; both at their start values (the same uniform state).
void BM_AbstractionCostEval(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  auto model = build_cell_discharge(1.0, 1.0);
  Assembly a(*model);
  const flat::FlatP2D f(battery::smith_cell(), flat::Mesh{}, 1.0, 6.0);
  const int na = a.size(), nf = f.size();
  std::vector<double> ya(na), ypa(na), ra(na), ones(na, 1.0), cjs(na, 25.0), va(a.pattern().nnz());
  std::vector<double> yf(nf), ypf(nf), rf(nf), vf(f.nnz());
  a.start_values(ya.data(), ypa.data());
  f.start(yf.data(), ypf.data());
  for (auto _ : state) {
    switch (which) {
      case 0: a.residual(0.0, ya.data(), ypa.data(), ra.data()); break;
      case 1: f.residual(yf.data(), ypf.data(), rf.data()); break;
      case 2: a.jacobian(0.0, ya.data(), ypa.data(), ones.data(), cjs.data(), va.data()); break;
      default: f.jacobian(yf.data(), 25.0, vf.data()); break;
    }
    benchmark::ClobberMemory();
  }
  static const char* labels[] = {"assembled residual", "flat residual", "assembled AD Jacobian", "flat Jacobian"};
  state.SetLabel(labels[which]);
  state.counters["unknowns"] = which % 2 == 0 ? na : nf;
  state.counters["nnz"] = static_cast<double>(which % 2 == 0 ? a.pattern().nnz() : f.nnz());
}
BENCHMARK(BM_AbstractionCostEval)->DenseRange(0, 3);

// Arg: 0 assembled (Simulation on a built Assembly: consistent start, IDA,
// events); 1 flat with P2DCell's 7 root functions, started from the
// assembled model's consistent (y, y') mapped by name (the same initial
// conditions, computed once outside the timing; IDACalcIC still runs);
// 2 the same with the cut-off root only (what a hand-written discharge
// needs); 3 flat, 7 roots, from its own uniform start (IDACalcIC alone:
// the algebraic y' start at 0, which costs IDA some extra steps). The Assembly's
// construction (flattening, tracing, colouring), done once per model, is
// reported apart as build_ms.
void BM_AbstractionCostDischarge(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  auto model = build_cell_discharge(1.0, 1.0);
  const auto t0 = std::chrono::steady_clock::now();
  Assembly a(*model);
  const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const SolverOptions o = prepare_run({"cell-discharge", {}, {}, ""}).build.options;
  const flat::FlatP2D f(battery::smith_cell(), flat::Mesh{}, 1.0, 6.0);
  flat::FlatRunOptions fo;
  fo.rtol = o.rtol, fo.atol = o.atol, fo.t_end = o.t_end, fo.output_interval = o.output_interval;
  fo.all_roots = which != 2;
  std::vector<double> y0(f.size()), yp0(f.size());
  if (which == 1 || which == 2) {
    Simulation init(a, o);
    init.initialize();
    for (int j = 0; j < f.size(); ++j) {
      const int k = a.find(f.unknown_name(j));
      y0[j] = init.y()[k], yp0[j] = init.yp()[k];
    }
    fo.y0 = y0.data(), fo.yp0 = yp0.data();
  }
  double t_cut = 0.0;
  long steps = 0, residuals = 0, jacobians = 0;
  for (auto _ : state) {
    if (which == 0) {
      Simulation sim(a, o);
      sim.run();
      const SolverStats s = sim.stats();
      t_cut = sim.time(), steps = s.steps, residuals = s.residual_evals, jacobians = s.jacobian_evals;
    } else {
      const flat::FlatRunResult r = flat::run_flat_discharge(f, fo);
      t_cut = r.t_stop, steps = r.steps, residuals = r.residual_evals, jacobians = r.jacobian_evals;
    }
  }
  static const char* labels[] = {"assembled", "flat, 7 roots, same start", "flat, cut-off root only, same start",
                                 "flat, 7 roots, own start"};
  state.SetLabel(labels[which]);
  state.counters["unknowns"] = which == 0 ? a.size() : f.size();
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["residuals"] = static_cast<double>(residuals);
  state.counters["jacobians"] = static_cast<double>(jacobians);
  state.counters["t_cutoff_s"] = t_cut;
  state.counters["capacity_Ah"] = 6.0 * t_cut / 3600.0;
  if (which == 0) state.counters["build_ms"] = build_ms;
}
BENCHMARK(BM_AbstractionCostDischarge)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fchps
