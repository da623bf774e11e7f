// The particle's radial grids (components/battery/radial_grid.hpp) on their
// own: shell volumes and face coefficients, the exact sphere response they
// are measured against, and each grid's surface error under a constant
// flux from a uniform start (the particle of a constant-current discharge),
// solved exactly (battery::grid_surface_to_mean, checked here against the
// pseudo-steady limit it must reach on any grid).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <iterator>
#include <vector>

#include "fchps/components/battery/radial_grid.hpp"

namespace fchps {
namespace {

using battery::RadialGrid;
using battery::RadialSpacing;
using battery::radial_grid;

constexpr double kPi = 3.14159265358979323846;

using battery::grid_surface_to_mean;

std::vector<double> log_times(double t0, double t1, int count) {
  std::vector<double> t;
  for (int i = 0; i < count; ++i) t.push_back(t0 * std::pow(t1 / t0, double(i) / (count - 1)));
  return t;
}

// Largest relative error of the surface-to-mean difference over t.
double worst_relative_error(const RadialGrid& g, const std::vector<double>& t) {
  const auto d = grid_surface_to_mean(g, t);
  double worst = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double exact = battery::sphere_surface_to_mean(t[i]);
    worst = std::max(worst, std::abs(d[i] - exact) / exact);
  }
  return worst;
}

TEST(RadialGrid, ExactSphereResponseHasItsShortAndLongTimeLimits) {
  // Long times: the pseudo-steady parabola, surface - mean = R j / (5 D).
  EXPECT_NEAR(battery::sphere_surface_to_mean(3.0), 0.2, 1e-14);
  // Short times (Laplace inversion of tanh/(tanh - sqrt s) at large s):
  // 2 sqrt(t/pi) - 2 t + 4 t^1.5 / (3 sqrt(pi)) + O(t^2).
  for (double t : {1e-6, 1e-5, 1e-4}) {
    const double series = 2 * std::sqrt(t / kPi) - 2 * t + 4 * std::pow(t, 1.5) / (3 * std::sqrt(kPi));
    EXPECT_NEAR(battery::sphere_surface_to_mean(t) / series, 1.0, 10 * t) << t;
  }
  // The closed form below t = 0.01 and the eigen-series above it are one function.
  const double below = battery::sphere_surface_to_mean(0.01 * (1 - 1e-12)), above = battery::sphere_surface_to_mean(0.01);
  EXPECT_NEAR(below, above, 1e-13);
}

// At long times every grid holds the parabola c = -3 t - r^2 / 2 + C at its
// nodes (radial_grid.hpp), so its surface-to-mean difference tends to
// (1 - sum_k w_k r_k^2) / 2: an independent check of the response solver.
TEST(RadialGrid, StepResponseReachesThePseudoSteadyParabolaOnEveryGrid) {
  for (RadialSpacing sp : {RadialSpacing::Uniform, RadialSpacing::Geometric}) {
    for (int n : {3, 11, 41}) {
      const RadialGrid g = radial_grid(n, sp, 30.0);
      double m2 = 0;
      for (int k = 0; k < n; ++k) m2 += g.weight[k] * g.r[k] * g.r[k];
      EXPECT_NEAR(grid_surface_to_mean(g, {100.0})[0], 0.5 * (1.0 - m2), 1e-13) << n;
      EXPECT_NEAR(g.step_delta.back(), 0.5 * (1.0 - m2), 1e-10) << n;  // the table ends at t = 3
    }
  }
  // The surface error read back from the step response: zero with no
  // difference, the transient's error where the difference is still forming.
  const RadialGrid u = radial_grid(11, RadialSpacing::Uniform);
  EXPECT_EQ(u.surface_error(0.0), 0.0);
  const double d = grid_surface_to_mean(u, {1e-3})[0];
  EXPECT_NEAR(u.surface_error(d), std::abs(d - battery::sphere_surface_to_mean(1e-3)), 0.05 * d);
}

TEST(RadialGrid, ShellsFillTheSphereWithPositiveCoefficients) {
  for (RadialSpacing sp : {RadialSpacing::Uniform, RadialSpacing::Geometric, RadialSpacing::Matched}) {
    for (int n : {2, 4, 11, 16}) {
      const RadialGrid g = radial_grid(n, sp, 30.0, 1e-5);
      SCOPED_TRACE(n);
      double sum = 0;
      for (double w : g.weight) {
        EXPECT_GT(w, 0.0);
        sum += w;
      }
      EXPECT_NEAR(sum, 1.0, 1e-13);
      for (int k = 1; k < n; ++k) EXPECT_GT(g.conductance[k], 0.0);
      EXPECT_EQ(g.r.back(), 1.0);
      for (int k = 1; k < n; ++k) EXPECT_GT(g.r[k], g.r[k - 1]);
    }
  }
  // Uniform is the original vertex-centred scheme: shells between midpoints, dr = 1/(n-1).
  const RadialGrid u = radial_grid(11, RadialSpacing::Uniform);
  for (int k = 0; k < 11; ++k) {
    const double r0 = k == 0 ? 0.0 : (k - 0.5) / 10, r1 = k == 10 ? 1.0 : (k + 0.5) / 10;
    EXPECT_NEAR(u.weight[k], r1 * r1 * r1 - r0 * r0 * r0, 1e-15);
    if (k > 0) {
      EXPECT_NEAR(u.conductance[k], std::pow((k - 0.5) / 10, 2) * 10, 1e-12);
    }
  }
  // Geometric: the centre interval is `stretch` times the surface one.
  const RadialGrid geo = radial_grid(11, RadialSpacing::Geometric, 30.0);
  EXPECT_NEAR((geo.r[1] - geo.r[0]) / geo.surface_interval(), 30.0, 1e-9);
  EXPECT_THROW(radial_grid(40, RadialSpacing::Matched, 1.0, 1e-5), ModelError);  // no positive fit: a clear error
  EXPECT_THROW(radial_grid(11, RadialSpacing::Geometric, 0.5), ModelError);
}

// What separates the grids is the transient: over the window 1e-5 ... 3
// R^2/D (0.03 s ... 2.3 h for the Smith cathode), 11 nodes give the
// relative errors of the surface-to-mean difference printed below
// (measured: uniform 95 %, geometric(30) 52 %, matched 0.033 %).
TEST(RadialGrid, MatchedGridFollowsTheExactSurfaceResponseOverItsWindow) {
  const auto t = log_times(1e-5, 3.0, 120);
  const double uniform = worst_relative_error(radial_grid(11, RadialSpacing::Uniform), t);
  const double geometric = worst_relative_error(radial_grid(11, RadialSpacing::Geometric, 30.0), t);
  const RadialGrid matched_grid = radial_grid(11, RadialSpacing::Matched, 1.0, 1e-5);
  const double matched = worst_relative_error(matched_grid, t);
  std::cout << "11 nodes, worst relative error of (surface - mean) over t in [1e-5, 3] R^2/D: uniform " << uniform
            << ", geometric(30) " << geometric << ", matched " << matched << " (fit " << matched_grid.fit_error
            << ")\n";
  EXPECT_LT(matched, 1e-3);
  EXPECT_NEAR(matched, matched_grid.fit_error, 0.2 * matched_grid.fit_error);  // the fit is what the ladder does
  EXPECT_GT(uniform, 100 * matched);
  EXPECT_GT(geometric, 100 * matched);
  // Fewer nodes, same window: still better than 11 uniform nodes by far.
  EXPECT_LT(worst_relative_error(radial_grid(6, RadialSpacing::Matched, 1.0, 1e-5), t), 0.05);
}

// The geometric family with its stretch fixed is one smooth map refined:
// second order. Surface-to-mean difference at t = 0.01 R^2/D (a diffusion
// layer 0.1 R deep) for n = 11, 21, 41.
TEST(RadialGrid, GeometricGridConvergesAtSecondOrder) {
  const std::vector<double> t = {0.01};
  const double exact = battery::sphere_surface_to_mean(0.01);
  double e[3];
  const int n[3] = {11, 21, 41};
  for (int k = 0; k < 3; ++k) e[k] = grid_surface_to_mean(radial_grid(n[k], RadialSpacing::Geometric, 30.0), t)[0] - exact;
  const double p1 = std::log2(std::abs(e[0] / e[1])), p2 = std::log2(std::abs(e[1] / e[2]));
  std::cout << "geometric(30) errors at t = 0.01: " << e[0] << " / " << e[1] << " / " << e[2] << ", orders " << p1
            << ", " << p2 << "\n";
  EXPECT_NEAR(p2, 2.0, 0.3);
  EXPECT_GT(p1, 1.5);
}

// Each process computes a mesh's grid once: asked for in turns, every mesh
// gets its own grid (the matched one equal to a fresh fit, bit for bit), and
// a bad argument is still rejected after a good grid of the same size.
TEST(RadialGrid, ReusedGridsBelongToTheirMesh) {
  struct Mesh { int n; RadialSpacing spacing; double stretch, t_min; };
  const Mesh meshes[] = {{11, RadialSpacing::Matched, 1.0, 1e-5}, {11, RadialSpacing::Matched, 1.0, 1e-4},
                         {6, RadialSpacing::Matched, 1.0, 1e-5}, {11, RadialSpacing::Geometric, 30.0, 1e-5},
                         {11, RadialSpacing::Geometric, 10.0, 1e-5}, {11, RadialSpacing::Uniform, 1.0, 1e-5}};
  std::vector<RadialGrid> first;
  for (const Mesh& m : meshes) first.push_back(radial_grid(m.n, m.spacing, m.stretch, m.t_min));
  for (int round = 0; round < 2; ++round)
    for (std::size_t k = 0; k < std::size(meshes); ++k) {
      const Mesh& m = meshes[k];
      const RadialGrid g = radial_grid(m.n, m.spacing, m.stretch, m.t_min);
      EXPECT_EQ(g.weight, first[k].weight) << k;
      EXPECT_EQ(g.conductance, first[k].conductance) << k;
      EXPECT_EQ(g.step_delta, first[k].step_delta) << k;
      if (m.spacing == RadialSpacing::Matched) {
        const RadialGrid fresh = battery::matched_radial_grid(m.n, m.t_min);
        EXPECT_EQ(g.weight, fresh.weight) << k;
        EXPECT_EQ(g.conductance, fresh.conductance) << k;
      }
    }
  EXPECT_NE(first[0].weight, first[1].weight);  // the window start is part of the mesh
  EXPECT_NE(first[3].weight, first[4].weight);  // so is the stretch
  EXPECT_THROW(radial_grid(11, RadialSpacing::Geometric, 0.5), ModelError);
  EXPECT_THROW(radial_grid(11, RadialSpacing::Matched, 1.0, 0.5), ModelError);
}

}  // namespace
}  // namespace fchps
