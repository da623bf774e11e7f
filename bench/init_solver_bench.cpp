// The initialisation's nonlinear solver, ours (framework/initial_newton.cpp)
// against SUNDIALS KINSOL with the same KLU and the same exact Jacobian, on
// the hard starts of the scenarios. Each problem is posed as
// Simulation::initialize poses it: the consistent start from the
// components' start values (algebraic y and differential y'), and, for a
// scenario with a steady-state start, the steady solve from that consistent
// point (chosen states' y' = 0). Both solvers start from the same values.
// A report, not a test: it prints one markdown table (docs/architecture.md
// quotes it). Usage: fchps_init_solver_bench [repeats, default 5]
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fchps/framework/initial_newton.hpp"
#include "fchps/framework/solver.hpp"
#include "fchps/app/run.hpp"

namespace fchps {
namespace {

using Clock = std::chrono::steady_clock;

struct Problem {
  std::string name;
  double t = 0.0;
  std::vector<double> y, yp;
  std::vector<char> unknown_is_y;
  double rtol = 1e-6, atol = 1e-8;
};

struct Result {
  bool ok = false;
  std::string flag;
  long iterations = 0, residual_evals = 0, jacobian_evals = 0;
  double seconds = 0.0;
  std::vector<double> y, yp;
};

// The weights of the problem's start point: 1/(rtol |value| + atol_j).
std::vector<double> weights(const Assembly& a, const Problem& p) {
  const auto& u = a.unknowns();
  std::vector<double> w(a.size());
  for (int j = 0; j < a.size(); ++j) {
    const double ref = p.unknown_is_y[j] ? p.y[j] : p.yp[j];
    const double atol = u[j].abs_tol > 0 ? u[j].abs_tol : p.atol * u[j].nominal;
    w[j] = 1.0 / (std::max(p.rtol, 1e-10) * std::abs(ref) + atol);
  }
  return w;
}

Result ours(const Assembly& a, const Problem& p) {
  Result res;
  res.y = p.y;
  res.yp = p.yp;
  InitialNewton newton(a, 0);
  NewtonCounts counts;
  const auto start = Clock::now();
  try {
    newton.solve(p.t, res.y, res.yp, p.unknown_is_y, p.rtol, p.atol, p.name.c_str(), counts);
    res.ok = true;
    res.flag = "converged";
  } catch (const SolverError& e) {
    res.flag = std::string("failed: ") + e.what();
  }
  res.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  res.iterations = counts.iterations;
  res.jacobian_evals = counts.jacobians;
  res.residual_evals = counts.residual_evals;
  return res;
}

// KINSOL on u = (y_j or y'_j per column), F(u) = the residual.
struct KinsolData {
  const Assembly* a;
  const Problem* p;
  std::vector<double> y, yp, seed_a, seed_b;
  void scatter(const double* u) {
    for (int j = 0; j < a->size(); ++j) (p->unknown_is_y[j] ? y[j] : yp[j]) = u[j];
  }
};

int kin_residual(N_Vector u, N_Vector f, void* user) {
  auto* d = static_cast<KinsolData*>(user);
  d->scatter(N_VGetArrayPointer(u));
  double* r = N_VGetArrayPointer(f);
  d->a->residual(d->p->t, d->y.data(), d->yp.data(), r);
  for (int i = 0; i < d->a->size(); ++i)
    if (!std::isfinite(r[i])) return 1;  // recoverable: the line search backs off
  return 0;
}

int kin_jacobian(N_Vector u, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector) {
  auto* d = static_cast<KinsolData*>(user);
  d->scatter(N_VGetArrayPointer(u));
  const SparsityPattern& P = d->a->pattern();
  std::copy(P.colptr.begin(), P.colptr.end(), SUNSparseMatrix_IndexPointers(J));
  std::copy(P.rowind.begin(), P.rowind.end(), SUNSparseMatrix_IndexValues(J));
  d->a->jacobian(d->p->t, d->y.data(), d->yp.data(), d->seed_a.data(), d->seed_b.data(), SUNSparseMatrix_Data(J));
  return 0;
}

void quiet(int, const char*, const char*, char*, void*) {}

struct KinsolVariant {
  const char* name;
  int strategy;  // KIN_NONE or KIN_LINESEARCH
  long msbset;   // Jacobian re-evaluated every msbset iterations (1: exact Newton)
};

Result kinsol(const Assembly& a, const Problem& p, const KinsolVariant& v) {
  const int n = a.size();
  KinsolData d{&a, &p, p.y, p.yp, std::vector<double>(n), std::vector<double>(n)};
  for (int j = 0; j < n; ++j) {
    d.seed_a[j] = p.unknown_is_y[j] ? 1.0 : 0.0;
    d.seed_b[j] = p.unknown_is_y[j] ? 0.0 : 1.0;
  }
  Result res;
  SUNContext ctx = nullptr;
  SUNContext_Create(nullptr, &ctx);
  N_Vector u = N_VNew_Serial(n, ctx), u_scale = N_VNew_Serial(n, ctx), f_scale = N_VNew_Serial(n, ctx);
  const std::vector<double> w = weights(a, p);
  const auto start = Clock::now();
  // Residual rows scaled so that one tolerance unit of every unknown moves
  // a row by about one: f_scale_i = 1 / sum_j |J_ij| / w_j at the start
  // (one Jacobian, counted). KINSOL needs a residual scale for its test;
  // ours does without (its tests are on the weighted Newton step).
  const SparsityPattern& P = a.pattern();
  std::vector<double> J0(P.nnz()), row(n, 0.0);
  a.jacobian(p.t, p.y.data(), p.yp.data(), d.seed_a.data(), d.seed_b.data(), J0.data());
  for (int j = 0; j < n; ++j)
    for (int64_t k = P.colptr[j]; k < P.colptr[j + 1]; ++k) row[P.rowind[k]] += std::abs(J0[k]) / w[j];
  for (int j = 0; j < n; ++j) {
    NV_Ith_S(u, j) = p.unknown_is_y[j] ? p.y[j] : p.yp[j];
    NV_Ith_S(u_scale, j) = w[j];
    NV_Ith_S(f_scale, j) = row[j] > 0 ? 1.0 / row[j] : 1.0;
  }
  SUNMatrix J = SUNSparseMatrix(n, n, P.nnz(), CSC_MAT, ctx);
  SUNLinearSolver LS = SUNLinSol_KLU(u, J, ctx);
  void* mem = KINCreate(ctx);
  KINSetErrHandlerFn(mem, quiet, nullptr);
  KINInit(mem, kin_residual, u);
  KINSetUserData(mem, &d);
  KINSetLinearSolver(mem, LS, J);
  KINSetJacFn(mem, kin_jacobian);
  KINSetMaxSetupCalls(mem, v.msbset);
  // Converged when the scaled residual is below 1e-6 tolerance units (ours:
  // the weighted step). KINSOL's step measure is |du_j| / (|u_j| + 1/D_j)
  // with D_j our weight, about the relative step: 1e-6 tolerance units are
  // about rtol * 1e-6 of it.
  KINSetFuncNormTol(mem, 1e-6);
  KINSetScaledStepTol(mem, 1e-6 * p.rtol);
  KINSetMaxNewtonStep(mem, 1e300);  // no cap on the Newton step: ours has none
  const int flag = KINSol(mem, u, v.strategy, u_scale, f_scale);
  res.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  res.ok = flag >= 0;
  char* name = KINGetReturnFlagName(flag);
  res.flag = name;
  std::free(name);
  KINGetNumNonlinSolvIters(mem, &res.iterations);
  KINGetNumFuncEvals(mem, &res.residual_evals);
  KINGetNumJacEvals(mem, &res.jacobian_evals);
  ++res.jacobian_evals;  // the one of the row scaling
  d.scatter(N_VGetArrayPointer(u));
  res.y = d.y;
  res.yp = d.yp;
  KINFree(&mem);
  SUNLinSolFree(LS);
  SUNMatDestroy(J);
  for (N_Vector x : {u, u_scale, f_scale}) N_VDestroy(x);
  SUNContext_Free(&ctx);
  return res;
}

// The problems of one scenario's initialisation, from its start values.
std::vector<Problem> problems_of(const std::string& scenario, const Assembly& a, const SolverOptions& o) {
  Problem p;
  p.t = o.t0;
  p.rtol = o.rtol;
  p.atol = o.atol;
  p.y.resize(a.size());
  p.yp.resize(a.size());
  const_cast<Assembly&>(a).reset_discrete(o.t0);
  a.start_values(p.y.data(), p.yp.data());
  for (const auto& [name, value] : o.start_values) p.y[a.find(name)] = value;
  const auto& u = a.unknowns();
  p.unknown_is_y.resize(a.size());
  for (int j = 0; j < a.size(); ++j) p.unknown_is_y[j] = !u[j].differential;
  p.name = scenario + ": consistent start";
  std::vector<Problem> out{p};
  if (o.init != InitMode::SteadyState) return out;
  Result consistent = ours(a, p);  // the steady solve starts where the consistent one ended
  if (!consistent.ok) return out;
  Problem s = p;
  s.name = scenario + ": steady-state start";
  s.y = consistent.y;
  s.yp = consistent.yp;
  std::vector<char> steady(a.size(), o.steady_states.empty() ? 1 : 0);
  for (const auto& name : o.steady_states) steady[a.find(name)] = 1;
  for (int j = 0; j < a.size(); ++j) {
    s.unknown_is_y[j] = !u[j].differential || steady[j];
    if (u[j].differential && s.unknown_is_y[j]) s.yp[j] = 0.0;
  }
  out.push_back(s);
  return out;
}

// Largest distance of b from a in units of the tolerances of a.
double distance(const Assembly& a, const Problem& p, const Result& x, const Result& ref) {
  Problem at = p;
  at.y = ref.y;
  at.yp = ref.yp;
  const std::vector<double> w = weights(a, at);
  double d = 0;
  for (int j = 0; j < a.size(); ++j) {
    const double dx = p.unknown_is_y[j] ? x.y[j] - ref.y[j] : x.yp[j] - ref.yp[j];
    d = std::max(d, std::abs(dx) * w[j]);
  }
  return d;
}

}  // namespace
}  // namespace fchps

int main(int argc, char** argv) {
  using namespace fchps;
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 5;
  const std::vector<KinsolVariant> variants = {
      {"KINSOL line search, exact Newton", KIN_LINESEARCH, 1},
      {"KINSOL line search, Jacobian every 10 (default)", KIN_LINESEARCH, 10},
      {"KINSOL undamped, exact Newton", KIN_NONE, 1},
  };
  std::printf("Each cell: iterations / residual evaluations / Jacobian evaluations, best time of %d in ms; "
              "\"failed\" with the reason below the table.\n\n| problem | unknowns | ours |",
              repeats);
  for (const auto& v : variants) std::printf(" %s |", v.name);
  std::printf("\n|---|---|---|");
  for (std::size_t k = 0; k < variants.size(); ++k) std::printf("---|");
  std::printf("\n");
  // sim1 as it runs (the fuel cell warm-started from its own steady state)
  // and cold (from the components' start values); Robertson as it starts
  // and from a later state with every derivative guessed 0.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"sim1", ""}, {"sim1", "cold"}, {"fc-steady", ""}, {"cell-discharge", ""}, {"series-string", ""},
      {"robertson", ""}, {"robertson", "cold"}};
  std::vector<std::string> notes;
  double farthest = 0.0;  // between KINSOL's solutions and ours, in tolerance units
  for (const auto& [scenario, variant] : cases) {
    PreparedRun run = prepare_run(RunRequest{scenario, {}, {}, ""});
    Assembly a(*run.build.model);
    if (variant == "cold" && scenario == "sim1") run.build.options.start_values.clear();
    std::vector<Problem> list = problems_of(variant.empty() ? scenario : scenario + " (" + variant + ")", a, run.build.options);
    if (variant == "cold" && scenario == "robertson") {
      Problem& p = list.front();
      p.y = {0.5, 1e-5, 0.0};
      p.yp = {0.0, 0.0, 0.0};
    }
    for (const Problem& p : list) {
      auto best = [&](auto solve) {
        Result r = solve();
        for (int k = 1; k < repeats; ++k) r.seconds = std::min(r.seconds, solve().seconds);
        return r;
      };
      auto cell = [&](const char* solver, const Result& r) {
        if (!r.ok) notes.push_back(p.name + ", " + solver + ": " + r.flag);
        std::printf(" %s%ld / %ld / %ld, %.2f |", r.ok ? "" : "failed: ", r.iterations, r.residual_evals,
                    r.jacobian_evals, 1e3 * r.seconds);
      };
      const Result mine = best([&] { return ours(a, p); });
      std::printf("| %s | %d |", p.name.c_str(), a.size());
      cell("ours", mine);
      for (const auto& v : variants) {
        const Result r = best([&] { return kinsol(a, p, v); });
        cell(v.name, r);
        if (mine.ok && r.ok) farthest = std::max(farthest, distance(a, p, r, mine));
      }
      std::printf("\n");
    }
  }
  std::printf("\nWhere both converged, the solutions differ by at most %.2g tolerance units.\n", farthest);
  for (const auto& n : notes) std::printf("- %s\n", n.c_str());
  return 0;
}
