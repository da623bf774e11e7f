// Framework costs: residual, AD Jacobian and coloured-FD Jacobian per call,
// and whole runs, for the example circuits and the 2-D heat DAE at sizes
// up to 3 600 unknowns. Figures only: the issue tracker's goals live in
// bench/README.md, never in tests.
#include <benchmark/benchmark.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <klu.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fchps/components/battery/pack.hpp"
#include "fchps/components/battery/spme.hpp"
#include "fchps/components/control/ekf.hpp"
#include "fchps/components/reference/heat2d.hpp"
#include "fchps/framework/kept_pivot_lu.hpp"
#include "fchps/framework/recorder.hpp"
#include "fchps/app/run.hpp"
#include "fchps/systems/battery_systems.hpp"
#include "fchps/systems/circuits.hpp"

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
// The dense baseline: one residual per unknown (what a dense difference-quotient Jacobian costs).
void BM_JacobianDenseFD(benchmark::State& state) {
  Bench b(static_cast<int>(state.range(0)));
  const int n = b.a->size();
  std::vector<double> r0(n), r1(n), y = b.y, dense(static_cast<std::size_t>(n) * n);
  for (auto _ : state) {
    b.a->residual(0.0, y.data(), b.yp.data(), r0.data());
    for (int j = 0; j < n; ++j) {
      const double saved = y[j], h = 1.5e-8 * std::max(1.0, std::abs(saved));
      y[j] += h;
      b.a->residual(0.0, y.data(), b.yp.data(), r1.data());
      y[j] = saved;
      for (int i = 0; i < n; ++i) dense[static_cast<std::size_t>(j) * n + i] = (r1[i] - r0[i]) / h;
    }
    benchmark::DoNotOptimize(dense.data());
  }
  b.label(state);
}

// Whole Heat2D runs with each linear solver: arg 0 = m, arg 1 = 0 KLU-AMD, 1 KLU-COLAMD, 2 dense, 3 band.
void BM_LinearSolver(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0)), which = static_cast<int>(state.range(1));
  SolverStats last;
  for (auto _ : state) {
    reference::Heat2D heat("heat", m);
    Assembly a(heat);
    SolverOptions o = prepare_run({"heat2d", {}, {}, ""}).build.options;
    o.linear_solver = which <= 1 ? LinearSolver::KLU : (which == 2 ? LinearSolver::Dense : LinearSolver::Band);
    o.klu_ordering = which == 1 ? 1 : 0;
    Simulation sim(a, o);
    sim.run();
    last = sim.stats();
  }
  state.SetLabel(which == 0 ? "KLU-AMD" : which == 1 ? "KLU-COLAMD" : which == 2 ? "dense LU" : "band LU");
  state.counters["unknowns"] = m * m;
  state.counters["steps"] = static_cast<double>(last.steps);
  state.counters["setup_share"] = last.linear_setup_time_s / last.wall_time_s;
}

// One Newton matrix, factored and solved as IDA does at each Jacobian: KLU
// (a refactorisation on the kept analysis, IDA's usual call) against
// SUNDIALS' dense LU (a full factorisation every time), on the Heat2D matrix
// dF/dy + 25 dF/dy' at m x m (m = 60: 3 600 unknowns). Whole dense runs at
// 3 600 unknowns take many minutes (BM_LinearSolver stops at 900); this is
// the per-Jacobian ratio behind the goal "KLU >= 10x dense LU".
void BM_FactorAndSolve(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const bool dense = state.range(1) == 1;
  reference::Heat2D heat("heat", m);
  Assembly a(heat);
  const int n = a.size();
  const SparsityPattern& P = a.pattern();
  std::vector<double> y(n), yp(n), ones(n, 1.0), cj(n, 25.0), values(P.nnz());
  a.start_values(y.data(), yp.data());
  a.jacobian(0.0, y.data(), yp.data(), ones.data(), cj.data(), values.data());
  SUNContext ctx = nullptr;
  SUNContext_Create(nullptr, &ctx);
  N_Vector x = N_VNew_Serial(n, ctx), b = N_VNew_Serial(n, ctx);
  N_VConst(1.0, b);
  SUNMatrix A, work;
  SUNLinearSolver LS;
  if (dense) {
    A = SUNDenseMatrix(n, n, ctx);
    for (int64_t c = 0; c < P.cols; ++c)
      for (int64_t k = P.colptr[c]; k < P.colptr[c + 1]; ++k) SM_ELEMENT_D(A, P.rowind[k], c) = values[k];
    work = SUNDenseMatrix(n, n, ctx);
    LS = SUNLinSol_Dense(x, work, ctx);
  } else {
    A = SUNSparseMatrix(n, n, P.nnz(), CSC_MAT, ctx);
    std::copy(P.colptr.begin(), P.colptr.end(), SUNSparseMatrix_IndexPointers(A));
    std::copy(P.rowind.begin(), P.rowind.end(), SUNSparseMatrix_IndexValues(A));
    std::copy(values.begin(), values.end(), SUNSparseMatrix_Data(A));
    work = SUNSparseMatrix(n, n, P.nnz(), CSC_MAT, ctx);
    LS = SUNLinSol_KLU(x, work, ctx);
  }
  SUNLinSolInitialize(LS);
  SUNMatCopy(A, work);
  SUNLinSolSetup(LS, work);  // KLU: the analysis and first factorisation, outside the timing
  for (auto _ : state) {
    SUNMatCopy(A, work);  // dense LU overwrites its matrix; copied on both sides alike
    SUNLinSolSetup(LS, work);
    SUNLinSolSolve(LS, work, x, b, 0.0);
    benchmark::DoNotOptimize(N_VGetArrayPointer(x));
  }
  state.SetLabel(dense ? "dense LU" : "KLU-AMD refactor");
  state.counters["unknowns"] = n;
  SUNLinSolFree(LS);
  SUNMatDestroy(work);
  SUNMatDestroy(A);
  N_VDestroy(x);
  N_VDestroy(b);
  SUNContext_Free(&ctx);
}
BENCHMARK(BM_FactorAndSolve)->ArgsProduct({{30, 60}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_Run(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  SolverStats last;
  const SolverOptions o = prepare_run({which == 0 ? "rlc" : "heat2d", {}, {}, ""}).build.options;  // read once
  for (auto _ : state) {
    auto model = model_for(which);
    Assembly a(*model);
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

// A 1C discharge of the Smith cell to 2.8 V at several meshes (x cells per
// region and radial nodes); arg 0 = the default 300-state mesh.
void BM_CellDischarge1C(benchmark::State& state) {
  // The matched radial grid (the default) exists up to about 21 nodes: the finest mesh uses the geometric one.
  static const battery::P2DMesh meshes[] = {{12, 12, 12, 11}, {10, 5, 10, 10}, {20, 10, 20, 20}, {40, 20, 40, 20},
                                            {80, 40, 80, 40, battery::RadialSpacing::Geometric}};
  const battery::P2DMesh mesh = meshes[state.range(0)];
  SolverStats last;
  double t_cut = 0;
  int unknowns = 0;
  // The scenario's tolerances and outputs, read once: preparing the run
  // builds its own default cell, which is no part of this mesh's discharge.
  const SolverOptions o = prepare_run({"cell-discharge", {}, {}, ""}).build.options;
  for (auto _ : state) {
    auto model = build_cell_discharge(1.0, 1.0, mesh);
    Assembly a(*model);
    Simulation sim(a, o);
    sim.run();
    last = sim.stats();
    t_cut = sim.time();
    unknowns = a.size();
  }
  state.SetLabel(std::to_string(mesh.n_neg) + "/" + std::to_string(mesh.n_sep) + "/" + std::to_string(mesh.n_pos) +
                 " r" + std::to_string(mesh.n_r));
  state.counters["unknowns"] = unknowns;
  state.counters["steps"] = static_cast<double>(last.steps);
  state.counters["capacity_Ah"] = 6.0 * t_cut / 3600.0;
  state.counters["klu_share"] = last.linear_setup_time_s / last.wall_time_s;
  state.counters["jacobian_share"] = last.jacobian_time_s / last.wall_time_s;
  state.counters["residual_share"] = last.residual_time_s / last.wall_time_s;
}
BENCHMARK(BM_CellDischarge1C)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

// The paper's simulation 1 end to end (500 s, 310-state plant + controllers):
// wall time, real-time factor, steps, evaluations, KLU work and time shares.
// arg: KLU ordering (0 AMD, 1 COLAMD = the scenario's default).
void BM_Sim1(benchmark::State& state) {

  SolverStats last;
  int unknowns = 0, nonzeros = 0;
  double t_end = 0;
  for (auto _ : state) {
    PreparedRun sim1 = prepare_run({"sim1", {}, {}, ""});
    auto model = std::move(sim1.build.model);
    Assembly a(*model);
    SolverOptions o = sim1.build.options;
    o.klu_ordering = static_cast<int>(state.range(0));
    Simulation sim(a, o);
    sim.run();
    last = sim.stats();
    t_end = sim.time();
    unknowns = a.size();
    nonzeros = static_cast<int>(a.pattern().nnz());
  }
  state.SetLabel(state.range(0) == 0 ? "AMD" : "COLAMD");
  state.counters["unknowns"] = unknowns;
  state.counters["nonzeros"] = nonzeros;
  state.counters["real_time_factor"] = t_end / last.wall_time_s;
  state.counters["steps"] = static_cast<double>(last.steps);
  state.counters["residuals"] = static_cast<double>(last.residual_evals);
  state.counters["jacobians"] = static_cast<double>(last.jacobian_evals);
  state.counters["klu_factorizations"] = static_cast<double>(last.klu_factorizations);
  state.counters["klu_refactorizations"] = static_cast<double>(last.klu_refactorizations);
  state.counters["reinits"] = static_cast<double>(last.reinits);
  state.counters["residual_share"] = last.residual_time_s / last.wall_time_s;
  state.counters["jacobian_share"] = last.jacobian_time_s / last.wall_time_s;
  state.counters["klu_setup_share"] = last.linear_setup_time_s / last.wall_time_s;  // factorisations only
}
BENCHMARK(BM_Sim1)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(1);

// sim1 run to 1 s, for the benchmarks of one evaluation or solve at its state.
SolverOptions first_second(SolverOptions o) {
  o.t_end = o.t0 + 1.0;
  return o;
}
struct Sim1AtOneSecond {
  PreparedRun prepared = prepare_run({"sim1", {}, {}, ""});
  Assembly assembly{*prepared.build.model};
  Simulation sim{assembly, first_second(prepared.build.options)};
  Sim1AtOneSecond() { sim.run(); }
};

// sim1's iteration matrix dF/dy + 25 dF/dy' after 1 s (760 unknowns; one
// block of 559 and 201 singletons in KLU's block triangular form): one
// refactorisation on the kept pivots, or one solve, by KeptPivotLU (what the
// runs use) and by KLU's own klu_l_refactor / klu_l_solve, on the same
// pivots. Args: {0 KeptPivotLU, 1 KLU} x {0 refactorisation, 1 solve}.
void BM_Sim1LinearAlgebra(benchmark::State& state) {
  const bool by_klu = state.range(0) == 1, solve = state.range(1) == 1;
  Sim1AtOneSecond sim1;
  const Assembly& a = sim1.assembly;
  const Simulation& sim = sim1.sim;
  const SparsityPattern& P = a.pattern();
  const int n = a.size();
  std::vector<SuiteSparse_long> Ap(P.colptr.begin(), P.colptr.end()), Ai(P.rowind.begin(), P.rowind.end());
  std::vector<double> y = sim.y(), yp = sim.yp(), ones(n, 1.0), cj(n, 25.0), Ax(P.nnz()), b(n, 1.0), x(n);
  a.jacobian(sim.time(), y.data(), yp.data(), ones.data(), cj.data(), Ax.data());
  klu_l_common common;
  klu_l_defaults(&common);
  klu_l_symbolic* symbolic = klu_l_analyze(n, Ap.data(), Ai.data(), &common);
  klu_l_numeric* numeric = symbolic ? klu_l_factor(Ap.data(), Ai.data(), Ax.data(), symbolic, &common) : nullptr;
  KeptPivotLU lu;
  if (!numeric || !lu.capture(symbolic, numeric, &common, Ap.data(), Ai.data(), Ax.data())) {
    state.SkipWithError("sim1's matrix did not factor");
    return;
  }
  for (auto _ : state) {
    if (by_klu && solve) {
      std::copy(b.begin(), b.end(), x.begin());
      klu_l_solve(symbolic, numeric, n, 1, x.data(), &common);
    } else if (by_klu) {
      klu_l_refactor(Ap.data(), Ai.data(), Ax.data(), symbolic, numeric, &common);
    } else if (solve) {
      lu.solve(b.data(), x.data());
    } else {
      lu.refactor(Ax.data());
    }
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(by_klu ? "KLU " : "KeptPivotLU ") + (solve ? "solve" : "refactorisation"));
  state.counters["unknowns"] = n;
  state.counters["blocks"] = static_cast<double>(symbolic->nblocks);
  state.counters["factor_entries"] = static_cast<double>(numeric->lnz + numeric->unz + numeric->nzoff);
  klu_l_free_numeric(&numeric, &common);
  klu_l_free_symbolic(&symbolic, &common);
}
BENCHMARK(BM_Sim1LinearAlgebra)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);

// sim1's residual (760 rows from 46 components, the P2D cell's 443 among
// them) and its mass part dF/dy' (the cell's constant part copied, the
// others evaluated), at the state after 1 s: the per-evaluation costs of
// the whole system, not of one cell. arg: 0 residual, 1 mass part.
void BM_Sim1Residual(benchmark::State& state) {
  Sim1AtOneSecond sim1;
  const Assembly& a = sim1.assembly;
  const Simulation& sim = sim1.sim;
  const std::vector<double> y = sim.y(), yp = sim.yp();
  std::vector<double> r(a.size()), values(a.pattern().nnz());
  for (auto _ : state) {
    if (state.range(0) == 0) a.residual(sim.time(), y.data(), yp.data(), r.data());
    else a.mass_matrix(sim.time(), y.data(), yp.data(), values.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(state.range(0) == 0 ? "residual" : "mass part");
  state.counters["unknowns"] = a.size();
}
BENCHMARK(BM_Sim1Residual)->Arg(0)->Arg(1);

// Residual and AD Jacobian of the default P2D cell (443 unknowns in its circuit), and Jacobian / residual.
void BM_CellResidualAndJacobian(benchmark::State& state) {
  auto model = build_cell_discharge(1.0, 1.0);
  Assembly a(*model);
  const int n = a.size();
  std::vector<double> y(n), yp(n), r(n), ones(n, 1.0), cj(n, 25.0), values(a.pattern().nnz());
  a.start_values(y.data(), yp.data());
  const bool jacobian = state.range(0) == 1;
  for (auto _ : state) {
    if (jacobian) a.jacobian(0.0, y.data(), yp.data(), ones.data(), cj.data(), values.data());
    else a.residual(0.0, y.data(), yp.data(), r.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(jacobian ? "AD Jacobian" : "residual");
  state.counters["unknowns"] = n;
  state.counters["nnz"] = static_cast<double>(a.pattern().nnz());
  state.counters["sweeps"] = a.total_sweeps();
}
BENCHMARK(BM_CellResidualAndJacobian)->Arg(0)->Arg(1);

// Scaling with the number of individually modelled cells in series: wall time
// per simulated second of a 1C discharge (first 600 s), coarse 6/3/6 r6 cells.
void BM_SeriesStringScaling(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  SolverStats last;
  int unknowns = 0;
  for (auto _ : state) {
    auto model = build_series_string(K, 1.0, 1.0, 0.0, battery::P2DMesh{6, 3, 6, 6});
    Assembly a(*model);
    SolverOptions o;
    o.t_end = 600.0;
    o.output_interval = 60.0;
    o.rtol = 1e-6;
    o.atol = 1e-8;
    Simulation sim(a, o);
    sim.run();
    last = sim.stats();
    unknowns = a.size();
  }
  state.counters["cells"] = K;
  state.counters["unknowns"] = unknowns;
  state.counters["steps"] = static_cast<double>(last.steps);
  state.counters["wall_per_sim_s"] = last.wall_time_s / 600.0;
}
BENCHMARK(BM_SeriesStringScaling)->Arg(1)->Arg(4)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond);

// One EKF sample of sim1's filter (predict: RK4 on Dual<nx> and the Van
// Loan exponential of a 2nx x 2nx matrix; update), for the SPM with anode
// lag (12 states) and the SPMe (20 states): the cost per update of issue 16's
// comparison (docs/fchps.md).
template <class Model>
void BM_EkfSample(benchmark::State& state) {
  using EKF = control::ExtendedKalmanFilter<Model>;
  const auto cell = battery::paper_pack().cell;
  Model m;
  if constexpr (Model::nx == 12) m = Model{battery::SingleParticleModel<11>::from(cell, 0.5)};
  else m = Model::from(cell, 0.5);
  const auto x = m.uniform_state(0.5);
  typename EKF::Vx x0(x.data());
  typename EKF::Mx P = EKF::Mx::Identity() * 1e-4, Qc = EKF::Mx::Identity() * 1e-10;
  typename EKF::My R = EKF::My::Constant(25e-6);
  EKF ekf(m, {1.0, 10, control::EkfNoiseDiscretization::VanLoan}, x0, P, Qc, R);
  typename EKF::Vu u;
  u[0] = 10.0;
  typename EKF::Measurement y;
  y[0] = 3.6;
  for (auto _ : state) {
    ekf.predict(u);
    benchmark::DoNotOptimize(ekf.update(u, y));
  }
  state.SetLabel(std::to_string(Model::nx) + " states");
}
BENCHMARK(BM_EkfSample<battery::SpmWithAnodeLag<11>>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EkfSample<battery::SpmeModel<11, 3, 2, 3>>)->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_Residual)->Arg(0)->Arg(10)->Arg(40)->Arg(60);
BENCHMARK(BM_JacobianAD)->Arg(0)->Arg(10)->Arg(40)->Arg(60);
BENCHMARK(BM_JacobianColoredFD)->Arg(0)->Arg(10)->Arg(40)->Arg(60);
BENCHMARK(BM_JacobianDenseFD)->Arg(0)->Arg(10)->Arg(40);
BENCHMARK(BM_Run)->Arg(0)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LinearSolver)
    ->ArgsProduct({{10, 20, 30}, {0, 1, 2, 3}})
    ->Args({60, 0})
    ->Args({60, 1})
    ->Args({60, 3})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fchps

BENCHMARK_MAIN();
