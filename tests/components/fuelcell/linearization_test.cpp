// Linearisation of the fuel cell system at the B1 reference point, from the
// framework's own Jacobians: the generalised eigenvalues of
// (dF/dy + lambda dF/dy') v = 0 are the poles of the 9-state model
// (the algebraic unknowns give infinite ones). docs/references/fuel-cell.md §1.14: stable,
// from about -227 to -1.4 1/s; the cathode liquid water is a pure integrator
// (no equilibrium), so one pole sits at 0.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>

#include "support.hpp"
#include "fchps/systems/fuelcell_systems.hpp"

namespace fchps {
namespace {

Eigen::MatrixXd dense(const Assembly& a, const std::vector<double>& values) {
  const auto& P = a.pattern();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(a.equation_count(), a.size());
  for (int64_t c = 0; c < P.cols; ++c)
    for (int64_t k = P.colptr[c]; k < P.colptr[c + 1]; ++k) M(P.rowind[k], c) = values[k];
  return M;
}

TEST(FuelCellLinearization, PolesAtTheReferencePointAreStableAndInTheDocumentedRange) {
  auto model = build_fc_steady(191.0, 164.0);
  Assembly a(*model);
  Simulation sim(a, fc_options(1.0, 0.5));
  sim.initialize();  // steady state of the 8 equilibrating states
  const int n = a.size();
  std::vector<double> ones(n, 1.0), zeros(n, 0.0), values(a.pattern().nnz());
  a.jacobian(0.0, sim.y().data(), sim.yp().data(), ones.data(), zeros.data(), values.data());
  const Eigen::MatrixXd Fy = dense(a, values);
  a.jacobian(0.0, sim.y().data(), sim.yp().data(), zeros.data(), ones.data(), values.data());
  const Eigen::MatrixXd Fyp = dense(a, values);

  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(Fy, -Fyp);
  ASSERT_EQ(ges.info(), Eigen::Success);
  std::vector<std::complex<double>> poles;
  for (int k = 0; k < n; ++k) {
    const std::complex<double> alpha = ges.alphas()(k);
    const double beta = ges.betas()(k);
    if (std::abs(beta) > 1e-10 * std::max(1.0, std::abs(alpha))) poles.push_back(alpha / beta);
  }
  ASSERT_EQ(poles.size(), 9u) << "one finite pole per differential state";
  std::sort(poles.begin(), poles.end(), [](auto p, auto q) { return p.real() < q.real(); });
  std::string listing;
  for (auto p : poles) {
    listing += ' ';
    listing += std::to_string(p.real());
    if (p.imag() != 0) {
      listing += 'i';
      listing += std::to_string(p.imag());
    }
  }
  // The integrator of liquid cathode water: exactly 0 with a hard vapour cap;
  // the smooth cap (width 1e-2 m_v,max) damps it to ~ -7e-4 1/s, still 2000x
  // slower than any physical mode. Then 8 stable poles in the documented band.
  EXPECT_NEAR(poles.back().real(), 0.0, 1e-2) << listing;
  for (std::size_t k = 0; k + 1 < poles.size(); ++k) {
    EXPECT_LT(poles[k].real(), -1.0) << listing;
    EXPECT_GT(poles[k].real(), -260.0) << listing;
  }
  EXPECT_NEAR(poles.front().real(), -227.0, 0.1 * 227.0) << listing;          // fastest
  EXPECT_NEAR(poles[poles.size() - 2].real(), -1.4, 0.5) << listing;           // slowest decaying
  // docs/references/fuel-cell.md erratum 1: the physically correct model has the mode at -2.67
  // that the published (half-column) linear model moves to -1.65.
  EXPECT_TRUE(std::any_of(poles.begin(), poles.end(), [](auto p) { return std::abs(p.real() + 2.67) < 0.05; }))
      << listing;
  std::cout << "fuel cell poles at B1 [1/s]:" << listing << "\n";
}

}  // namespace
}  // namespace fchps
