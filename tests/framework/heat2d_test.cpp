// The 2-D heat DAE (SUNDIALS idaHeat2D_klu, v6.4.1): max norm of u at the
// tabulated times. The boundary guess 0.1 is wrong on purpose; the
// consistent initialisation must set it to 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fchps/components/reference/heat2d.hpp"
#include "support.hpp"
#include "fchps/systems/circuits.hpp"

namespace fchps {
namespace {

TEST(Heat2D, MaxNormMatchesSundialsReference) {
  auto sc = testing::prepare("heat2d");
  auto run = testing::simulate(std::move(sc.build.model), sc.build.options, {"u[*]"});
  const auto& rows = run.recorder->rows();
  ASSERT_EQ(run.recorder->names().size(), 100u);
  auto umax = [&](std::size_t k) {
    double m = 0;
    for (double v : rows[k]) m = std::max(m, std::abs(v));
    return m;
  };
  const double t_ref[] = {0.0, 0.01, 0.02, 0.04, 0.08, 0.16, 0.32, 0.64};
  const double u_ref[] = {9.75461e-01, 8.24056e-01, 6.88097e-01, 4.70961e-01,
                          2.16312e-01, 4.53210e-02, 1.98864e-03, 3.83238e-06};
  for (int k = 0; k < 8; ++k) {
    SCOPED_TRACE("t = " + std::to_string(t_ref[k]));
    EXPECT_NEAR(run.times()[k], t_ref[k], 1e-12);
    // The reference prints 6 digits; late values are near atol = 1e-8.
    EXPECT_LT(testing::relative_error(umax(k), u_ref[k]), k < 7 ? 1e-3 : 2e-2);
  }
  for (std::size_t k = 8; k < rows.size(); ++k) EXPECT_LT(umax(k), 1e-7);
  // Boundary values were corrected from the 0.1 guess to 0.
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(rows[0][i], 0.0, 1e-12);
}

TEST(Heat2D, StencilIsFoundByTracingAndColoured) {
  reference::Heat2D heat("heat", 10);
  Assembly a(heat);
  EXPECT_EQ(a.differential_count(), 64);  // interior points only
  // 5 entries per interior row, 1 per boundary row: the idaHeat2D_klu count.
  EXPECT_EQ(a.incidence().nnz(), 64 * 5 + 36);
  EXPECT_LE(a.max_colors(), 8);  // a 5-point stencil needs few colours: one AD sweep
  EXPECT_EQ(a.total_sweeps(), 1);
}

}  // namespace
}  // namespace fchps

namespace fchps {
namespace {

// Dense and band LU (kept for benchmarks) solve the same Newton systems as
// KLU: the same steps and the same trajectory to round-off.
TEST(Heat2D, LinearSolversAgree) {
  const SolverOptions heat2d_options = testing::prepare("heat2d").build.options;
  std::vector<std::vector<double>> finals;
  std::vector<long> steps;
  for (LinearSolver ls : {LinearSolver::KLU, LinearSolver::Dense, LinearSolver::Band}) {
    SolverOptions o = heat2d_options;
    o.linear_solver = ls;
    auto run = testing::simulate(std::move(testing::prepare("heat2d").build.model), o, {"u[*]"});
    finals.push_back(run.recorder->rows()[6]);  // t = 0.32
    steps.push_back(run.simulation->stats().steps);
  }
  for (int k = 1; k < 3; ++k) {
    EXPECT_EQ(steps[k], steps[0]);
    for (std::size_t i = 0; i < finals[0].size(); ++i) EXPECT_NEAR(finals[k][i], finals[0][i], 1e-12);
  }
}

}  // namespace
}  // namespace fchps
