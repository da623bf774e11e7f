// Radial grids for the spherical particles of the P2D cell (eq. 8 of Di
// Domenico et al. 2010, dc/dt = D/r^2 d/dr(r^2 dc/dr), flux j at r = R),
// discretised by vertex-centred finite volumes: node 0 at the centre, node
// n - 1 on the surface (its value is c_se), node k owns the shell between
// the faces f_k and f_{k+1} (f_0 = 0, f_n = R). Every face flux is computed
// once and added to the two shells it separates, so the particle's lithium
// sum_k V_k c_k changes exactly by the surface flux, whatever the spacing.
//
// Everything is stored for R = 1 (a grid is a shape; the cell scales it by
// its R_s parameters when it evaluates):
//   weight[k]      = f_{k+1}^3 - f_k^3: the shell volume over R^3/3 (sums to 1),
//   conductance[k] = f_k^2 / (r_k - r_{k-1}) for the face between k-1 and k
//                    (conductance[0] = 0), the two-point flux's coefficient.
// In physical units the row of node k is
//   dc_k/dt = 3 D / (R^2 weight_k) [g_{k+1} (c_{k+1} - c_k) - g_k (c_k - c_{k-1})]
//             - [k = n-1] 3 j / (R weight_{n-1}).
//
// Spacings:
//   Uniform   r_k = k / (n - 1), faces at the midpoints (the original scheme).
//   Geometric intervals shrinking toward the surface by a constant ratio q,
//             the centre interval `stretch` times the surface one
//             (q = stretch^(1/(n-2))), faces at the midpoints. With stretch
//             fixed, refining n is refining one smooth map r(xi), so the
//             scheme stays second order; stretch = 1 is Uniform.
//   Matched   the shells and faces of the n-node ladder whose surface
//             response matches the sphere's exact one (below) over
//             t >= t_min R^2/D: an optimal grid in the sense of Druskin and
//             Knizhnerman (staggered, faces not at midpoints), for a
//             constant D, which this model has.
// Uniform and Geometric carry the pseudo-steady profile c = a t + b r^2
// exactly at the nodes (the two-point flux of a quadratic is exact at a
// midpoint face); only the shells' quadrature of the mean of r^2 is
// approximate, an O(h^2) offset of the surface against the bulk. What they
// differ in is the transient near the surface, where a diffusion layer
// sqrt(D t) thinner than the outer interval is not resolved
// (docs/battery-accuracy.md).
//
// The matched grid. Under a unit outward flux from a uniform start (R = D
// = 1), the exact surface-to-mean difference is (Carslaw and Jaeger,
// Conduction of Heat in Solids, 1959, section 9.3)
//   Delta(t) = 1/5 - 2 sum_n exp(-lambda_n^2 t) / lambda_n^2,  tan(lambda_n) = lambda_n,
// i.e. the surface sees a pole at 0 (weight 3: the mean falls at 3 j) and
// one of weight 2 at each lambda_n^2. Any ladder of n shells with positive
// volumes and conductances has the same form with n - 1 poles mu_k and
// weights w_k > 0, and conversely (Stieltjes; Cauer's synthesis). So:
//   1. poles mu_k geometric from lambda_1^2 to F / t_min (one pole: at
//      F / t_min), weights by least
//      squares on the relative error of Delta at 200 times log-spaced over
//      [t_min, 3] (the modes have decayed by t = 3); F is scanned and the
//      best fit with every weight positive is kept;
//   2. Lanczos on diag(0, mu_1 ...) from sqrt(3, w_1 ...) gives the
//      tridiagonal operator whose first basis vector is the surface node;
//      the zero mode's components give the shell volumes (V_k = Q_0k^2 / 3,
//      so the volumes sum to the sphere's 1/3 exactly) and the
//      off-diagonals the face conductances.
// The ladder is then an ordinary conservative finite-volume particle:
// lithium is the same sum_k V_k c_k, and a positive ladder keeps every node
// between the extremes of its neighbours and the surface flux (a discrete
// maximum principle). Node radii are attached for plots only: faces at the
// radii that enclose the cumulative volumes, nodes spaced by f_k^2 / g_k from
// the surface inward (the centre node then need not sit at r = 0 exactly).
// Fits with every weight positive exist up to n of about 20; beyond that
// use Geometric, whose accuracy then suffices.
#pragma once

#include <string>
#include <vector>

#include "fchps/framework/model.hpp"

namespace fchps::battery {

enum class RadialSpacing { Uniform, Geometric, Matched };

struct RadialGrid {
  std::vector<double> r;            // node radii / R, r[0] = 0, r[n-1] = 1
  std::vector<double> face;         // face radii / R, face[0] = 0, face[n] = 1
  std::vector<double> weight;       // (face[k+1]^3 - face[k]^3), sums to 1
  std::vector<double> conductance;  // face[k]^2 / (r[k] - r[k-1]); [0] unused (0)
  int size() const { return static_cast<int>(r.size()); }
  // Width of the outermost interval / R (what resolves the surface layer).
  double surface_interval() const { return r.back() - r[r.size() - 2]; }
  // Matched grids: the window start t_min [R^2/D] and the fit's largest
  // relative error of Delta over the window (0 for the other spacings).
  double t_min = 0.0, fit_error = 0.0;
  // The grid's own step response, for the a-posteriori check of P2DCell:
  // under a unit outward flux from a uniform start, the surface-to-mean
  // difference step_delta[i] the shells hold and its error against the
  // exact sphere step_error[i] (both per j R / D), at times log-spaced from
  // 1e-9 to 3 R^2/D (step_delta non-decreasing).
  std::vector<double> step_delta, step_error;
  // The surface error to expect when the shells hold the surface-to-mean
  // difference `delta` (per j R / D) under a constant flux: the step
  // response read backwards. A state that is not a constant-flux transient
  // (a reversal, a rest) is read as if it were: an estimate, not a bound.
  double surface_error(double delta) const;
};

// The matched grid of n >= 2 nodes for the window t >= t_min R^2/D
// (ModelError if no fit with positive weights exists: use Geometric).
RadialGrid matched_radial_grid(int n, double t_min);

// Delta(t) above, the exact surface-to-mean difference of a unit sphere
// under a unit outward flux (the reference of the matched fit and its test):
// the eigen-series for t >= 0.01, below it its short-time closed form
// e^t (1 + erf(sqrt t)) - 1 - 3 t (exact up to terms of order exp(-1/t)).
double sphere_surface_to_mean(double t);

// `stretch`: Geometric's centre-to-surface interval ratio; `t_min`: Matched's window start [R^2/D].
RadialGrid radial_grid(int n, RadialSpacing spacing, double stretch = 1.0, double t_min = 1e-5);

const char* spacing_name(RadialSpacing spacing);  // "uniform", "geometric", "matched"

// The surface-to-mean difference of a grid's shells under a unit outward
// flux from a uniform start (R = D = 1), at the times t: the linear shell
// system solved exactly (eigen-decomposition), for comparison with
// sphere_surface_to_mean.
std::vector<double> grid_surface_to_mean(const RadialGrid& grid, const std::vector<double>& t);

}  // namespace fchps::battery
