// Open-circuit voltage of the Smith cell (and of an N_s-series pack) against
// the cathode-based SOC of P2DCell (`soc`), from the cell model's own OCPs
// U_p, U_n and stoichiometry windows: the curve of the paper's Fig. 5 that
// the LQ controller linearises, v_oc(SOC) and dv_oc/dSOC.
//
// Which anode stoichiometry belongs to a cathode SOC is a choice, because the
// Smith windows do not conserve lithium (docs/references/battery.md §1.2: 6.02 Ah cathode vs
// 7.19 Ah anode window):
//  * OcvPath::Windows (default): both electrodes at the same SOC in their own
//    windows, x = x0 + s (x100 - x0), y = y0 + s (y100 - y0). This is exactly
//    the open-circuit voltage of a P2DCell started uniform at soc0 = s
//    (ocv_at_soc; docs/references/battery.md §1.1), and what a pack model started at
//    the LQ operating point shows.
//  * OcvPath::LithiumConserving: both electrodes in their windows at an
//    anchor SOC (default 100 %), then the anode follows the lithium the
//    cathode takes: x = x(anchor) - (anchor - s) Q_p / (eps_n L_n c_max,n)
//    per unit area, i.e. the rest voltage of a cell discharged from the
//    anchor (x = 0.2158 at s = 0 from 100 %, Dualfoil's value). The two
//    paths differ by 44 mV at 0 %, 2.6 mV at 50 % and < 2.3 mV above 70 %
//    (anchor 100 %; measured in battery_pack_test.cpp).
//
// The table holds `points` equally spaced SOCs on [0, 1] (101: 1 % steps),
// node values exact, linear interpolation between nodes and linear
// extrapolation outside [0, 1]. voltage() and slope() are templated on the
// scalar (double, Dual, Jet, Tracer): the AD derivative of voltage() is the
// secant slope of its segment; slope() interpolates the exact node
// derivatives dv/dSOC (computed by forward AD of the OCPs), which is what a
// linearising controller should use.
#pragma once

#include <cmath>
#include <stdexcept>
#include <vector>

#include "fchps/components/battery/smith_cell.hpp"
#include "fchps/framework/dual.hpp"
#include "fchps/framework/scalar.hpp"

namespace fchps::battery {

enum class OcvPath { Windows, LithiumConserving };

struct OcvOptions {
  int points = 101;             // table nodes on [0, 1]
  double n_series = 1.0;        // pack: voltages and slopes times n_series
  OcvPath path = OcvPath::Windows;
  double anchor_soc = 1.0;      // LithiumConserving: SOC at which both electrodes sit in their windows
};

// Electrode stoichiometries (x = theta_n, y = theta_p) at a cathode SOC.
template <class T>
void stoichiometries_at_soc(const CellParams& p, const T& soc, OcvPath path, double anchor, T& x, T& y) {
  y = p.pos.theta_0 + soc * (p.pos.theta_100 - p.pos.theta_0);
  if (path == OcvPath::Windows) {
    x = p.neg.theta_0 + soc * (p.neg.theta_100 - p.neg.theta_0);
  } else {
    // Lithium per unit plate area: eps_n L_n c_n dx = -eps_p L_p c_p dy.
    const double ratio = (p.pos.eps_s * p.pos.L * p.pos.c_s_max) / (p.neg.eps_s * p.neg.L * p.neg.c_s_max);
    const double x_a = p.neg.theta_0 + anchor * (p.neg.theta_100 - p.neg.theta_0);
    const double y_a = p.pos.theta_0 + anchor * (p.pos.theta_100 - p.pos.theta_0);
    x = x_a - ratio * (y - y_a);
  }
}

// Exact cell OCV [V] at a cathode SOC (any scalar type).
template <class T>
T cell_ocv(const CellParams& p, const T& soc, OcvPath path = OcvPath::Windows, double anchor = 1.0) {
  T x, y;
  stoichiometries_at_soc(p, soc, path, anchor, x, y);
  return U_p(y) - U_n(x);
}

// Exact dv_oc/dSOC [V per unit SOC] of the cell, by forward AD.
inline double cell_ocv_slope(const CellParams& p, double soc, OcvPath path = OcvPath::Windows, double anchor = 1.0) {
  Dual<1> s(soc);
  s.d[0] = 1.0;
  return cell_ocv(p, s, path, anchor).d[0];
}

class OcvTable {
 public:
  OcvTable(std::vector<double> v, std::vector<double> dv) : v_(std::move(v)), dv_(std::move(dv)) {
    if (v_.size() < 2 || v_.size() != dv_.size()) throw std::invalid_argument("OcvTable: need >= 2 nodes, v and dv alike");
    h_ = 1.0 / double(v_.size() - 1);
  }
  int size() const { return static_cast<int>(v_.size()); }
  double step() const { return h_; }
  double soc_at(int k) const { return k * h_; }
  const std::vector<double>& node_voltages() const { return v_; }
  const std::vector<double>& node_slopes() const { return dv_; }

  // Open-circuit voltage [V], linear in each segment.
  template <class T> T voltage(const T& soc) const { return interpolate(v_, soc); }
  // dv_oc/dSOC [V], the node derivatives interpolated linearly.
  template <class T> T slope(const T& soc) const { return interpolate(dv_, soc); }

 private:
  template <class T> T interpolate(const std::vector<double>& f, const T& soc) const {
    const double s = value_of(soc);
    int k = static_cast<int>(std::floor(s / h_));
    if (k < 0) k = 0;
    if (k > size() - 2) k = size() - 2;
    const double s0 = k * h_;
    return f[k] + (soc - s0) * ((f[k + 1] - f[k]) / h_);
  }
  std::vector<double> v_, dv_;
  double h_ = 1.0;
};

// The table of the cell (n_series = 1) or of an n_series pack.
inline OcvTable make_ocv_table(const CellParams& p, const OcvOptions& o = {}) {
  if (o.points < 2) throw std::invalid_argument("make_ocv_table: points must be >= 2");
  std::vector<double> v(o.points), dv(o.points);
  for (int k = 0; k < o.points; ++k) {
    const double s = double(k) / double(o.points - 1);
    v[k] = o.n_series * cell_ocv(p, s, o.path, o.anchor_soc);
    dv[k] = o.n_series * cell_ocv_slope(p, s, o.path, o.anchor_soc);
  }
  return OcvTable(std::move(v), std::move(dv));
}

}  // namespace fchps::battery
