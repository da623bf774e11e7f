#include "support.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "fchps/framework/solver_settings.hpp"

namespace fchps::testing {

CommandResult shell(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return {-1, "popen failed for: " + command};
  std::string out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

Run simulate(std::unique_ptr<Component> model, const SolverOptions& options, const std::vector<std::string>& record) {
  Run run;
  run.model = std::move(model);
  run.assembly = std::make_unique<Assembly>(*run.model);
  run.recorder = std::make_unique<Recorder>(*run.assembly, record);
  run.simulation = std::make_unique<Simulation>(*run.assembly, options);
  run.simulation->add_observer(run.recorder.get());
  run.simulation->run();
  return run;
}

SolverOptions tight(double t_end, double output_interval) { return solver_options(t_end, output_interval, 1e-10, 1e-12); }

PreparedRun prepare(const std::string& target, const KeyValues& sets) { return prepare_run({target, sets, {}, ""}); }

std::vector<std::string> all_targets() {
  std::vector<std::string> out;
  for (const auto& t : list_targets()) out.push_back(t.name);
  return out;
}

double TargetRun::figure(const std::string& name) const {
  for (const auto& [k, v] : figures)
    if (k == name) return v;
  ADD_FAILURE() << "no summary figure " << name;
  return NAN;
}

std::unique_ptr<TargetRun> run_target(const std::string& target, const KeyValues& sets) {
  auto r = std::make_unique<TargetRun>();
  r->prepared = prepare(target, sets);
  SystemBuild& b = r->prepared.build;
  r->assembly = std::make_unique<Assembly>(assemble(r->prepared));
  r->recorder = make_recorder(r->prepared, *r->assembly, "");
  r->sim = std::make_unique<Simulation>(*r->assembly, b.options);
  r->sim->add_observer(r->recorder.get());
  r->sim->run();
  for (const auto& rule : b.figures) rule(RunData{*r->recorder, *r->sim}, r->figures);
  return r;
}

std::vector<double> local_residuals(const AtomicComponent& c, const std::map<std::string, double>& x,
                                    const std::map<std::string, double>& xp) {
  const Assembly a = Assembly::isolated(c);
  std::vector<double> y(a.size(), 0.0), yp(a.size(), 0.0), r(a.equation_count());
  for (const auto& [name, v] : x) y.at(a.find(name)) = v;
  for (const auto& [name, v] : xp) yp.at(a.find(name)) = v;
  a.residual(0.0, y.data(), yp.data(), r.data());
  return r;
}

// AD against central finite differences, and a dense check that the traced
// pattern holds every dependency, at the random points the catalog test uses
// (seeds 1-3, unknowns = nominal x U(0.5, 1.5)).
void expect_jacobian_matches(Assembly& a, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.5, 1.5), s(-1.0, 1.0);
  const int n = a.size();
  std::vector<double> y, yp, A(n, 1.0), B(n, 37.5), ad(a.pattern().nnz()), fd(a.pattern().nnz());
  for (int j = 0; j < n; ++j) {
    y.push_back(a.unknowns()[j].nominal * u(rng));
    yp.push_back(a.unknowns()[j].nominal * s(rng));
  }
  a.jacobian(0.3, y.data(), yp.data(), A.data(), B.data(), ad.data());
  a.jacobian_fd(0.3, y.data(), yp.data(), A.data(), B.data(), fd.data(), true);
  const auto& P = a.pattern();
  std::vector<double> scale(a.equation_count(), 1.0);
  for (int64_t k = 0; k < P.nnz(); ++k) scale[P.rowind[k]] = std::max(scale[P.rowind[k]], std::abs(ad[k]));
  for (int col = 0; col < n; ++col)
    for (int64_t k = P.colptr[col]; k < P.colptr[col + 1]; ++k) {
      ASSERT_TRUE(std::isfinite(ad[k]));
      EXPECT_LT(std::abs(ad[k] - fd[k]) / scale[P.rowind[k]], 1e-6)
          << a.equation_names()[P.rowind[k]] << " / " << a.unknowns()[col].name << ": AD " << ad[k] << " FD " << fd[k];
    }
  const int rows = a.equation_count();
  std::vector<double> r0(rows), r1(rows);
  a.residual(0.3, y.data(), yp.data(), r0.data());
  for (int j = 0; j < n; ++j)
    for (int which = 0; which < 2; ++which) {
      double& v = which == 0 ? y[j] : yp[j];
      const double saved = v, h = 1e-6 * std::max(1.0, std::abs(v));
      v += h;
      a.residual(0.3, y.data(), yp.data(), r1.data());
      v = saved;
      for (int i = 0; i < rows; ++i) {
        if (std::abs(r1[i] - r0[i]) > 1e-12 * std::max(1.0, std::abs(r0[i]))) {
          EXPECT_GE(a.pattern().slot(i, j), 0) << a.equation_names()[i] << " depends on " << a.unknowns()[j].name;
        }
      }
    }
}

double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::max(std::abs(reference), 1e-300);
}

}  // namespace fchps::testing
