// Battery packs built from the P2D cell of p2d_cell.hpp.
//
// * PackScaler: an ideal N_s x N_p "scaling" two-port (atomic).
// * ScaledPack: a Composite of ONE P2DCell `cell` and a PackScaler `scale`,
//   pack-level pins p, n: an N_s x N_p pack of identical cells at the cost of
//   one cell.
// * SeriesString: K individually modelled P2DCells `cell0 .. cell{K-1}` in
//   series through ordinary electrical connections, pins p, n; each cell may
//   have its own CellParams (spread_cells() draws a reproducible spread).
// * paper_pack(): the pack of Di Domenico et al. 2010 mapped onto the Smith
//   cell (28 s x 1 p, plate area scaled to a 10 Ah cathode window).
//
// Why a Composite and not one atomic wrapper: an atomic component owns its
// unknowns and equations, and P2DCell's residual is final (Atomic CRTP), so
// an atomic ScaledPack would have to duplicate the whole cell. A separate
// scaling two-port keeps the cell untouched and reuses it exactly: the pack's
// DAE contains the very same cell equations with the cell current.
//
// PackScaler relations (cell side pins a -> cell.p, b -> cell.n; pack side
// pins p, n; every pin current positive into the scaler):
//     p.v - n.v       = N_s (a.v - b.v)        pack voltage = N_s cell voltage
//     N_p a.i + p.i   = 0                      cell current = pack current / N_p
//     a.i + b.i + p.i + n.i = 0,  b.v = n.v    common negative rail
// With I_cell = a.i (discharge current out of cell.p into a) and
// I_pack = -p.i (the current leaving the pack at p): I_cell = I_pack / N_p.
// These are NOT power-conserving, on purpose: one modelled cell stands for
// N_s N_p identical cells, so the pack power is
//     P_pack = V_pack I_pack = (N_s V_cell)(N_p I_cell) = N_s N_p P_cell.
// A power-conserving ideal transformer (v_out = N v_in, i_in = N i_out) would
// give the cell N times the pack current instead, which is wrong for a
// series string. The scaler makes up the difference (N_s N_p - 1) P_cell: it
// is a bookkeeping device, not a converter.
// The cell side has no Ground of its own: b.v = n.v ties the cell's negative
// to the pack's negative (the pack network's reference, supplied by the
// user, fixes both), so a missing pack Ground is still reported. The
// cell-side KCL a.i + b.i = 0 follows from the cell's own current balance;
// with it the combined row gives p.i + n.i = 0.
// Outputs: scale.v (pack voltage p.v - n.v), scale.i (pack discharge current
// n.i = -p.i); the cell keeps v, i, soc, soc_n, and its v_min/v_max cut-offs
// stop the run at N_s x 2.8 V / N_s x 4.3 V.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "fchps/components/battery/ocv_table.hpp"
#include "fchps/components/battery/p2d_cell.hpp"
#include "fchps/components/battery/smith_cell.hpp"
#include "fchps/components/electrical/pin.hpp"
#include "fchps/framework/text.hpp"

namespace fchps::battery {

class PackScaler : public Atomic<PackScaler> {
 public:
  PackScaler(std::string name, double n_series = 1.0, double n_parallel = 1.0)
      : Atomic(std::move(name)),
        N_s(*this, "N_s", n_series, "1", "cells in series represented by the one cell", Bounds::positive()),
        N_p(*this, "N_p", n_parallel, "1", "strings in parallel represented by the one cell", Bounds::positive()) {
    // Pack power delivered at p, n (discharge positive): N_s N_p times the cell's.
    observable("P", "W", "pack power v i", [this](const Reading& r) { return r(v) * r(i); });
  }
  std::string type_name() const override { return "battery.PackScaler"; }

  electrical::Pin a{*this, "a"}, b{*this, "b"};  // cell side: a to cell.p, b to cell.n
  electrical::Pin p{*this, "p"}, n{*this, "n"};  // pack side
  Var v = variable("v", {.unit = "V", .description = "pack voltage p.v - n.v"});
  Var i = variable("i", {.unit = "A", .description = "pack discharge current n.i = -p.i"});

  template <class T> void equations(Local<T>& e) const {
    e[voltage_ratio] = (e(p.v) - e(n.v)) - N_s() * (e(a.v) - e(b.v));
    e[current_ratio] = N_p() * e(a.i) + e(p.i);
    e[current_balance] = e(a.i) + e(b.i) + e(p.i) + e(n.i);
    e[common_negative] = e(b.v) - e(n.v);
    e[voltage_out] = e(v) - (e(p.v) - e(n.v));
    e[current_out] = e(i) - e(n.i);
  }
  void start(double* x, double*) const override {
    // The cell-side start (an OCV of ~3.9 V) scaled up, so the pack-side
    // guesses are near the solution whatever drives the pack.
    if (x[p.v.index] == x[n.v.index] && x[a.v.index] != x[b.v.index])
      x[p.v.index] = x[n.v.index] + N_s() * (x[a.v.index] - x[b.v.index]);
  }

 private:
  Eq voltage_ratio = equation("voltage_ratio"), current_ratio = equation("current_ratio"),
     current_balance = equation("current_balance"), common_negative = equation("common_negative"),
     voltage_out = equation("voltage_out"), current_out = equation("current_out");

 public:
  Parameter N_s, N_p;
};

// N_s x N_p pack of identical cells from one P2DCell. Children: `cell`,
// `scale`; pins p, n (exposed from scale). Parameters by path:
// "cell.<any P2DCell parameter>", "scale.N_s", "scale.N_p".
class ScaledPack : public Composite {
 public:
  ScaledPack(std::string name, int n_series, int n_parallel, const CellParams& cell_params = smith_cell(),
             P2DMesh mesh = {}, double soc0 = 1.0)
      : Composite(std::move(name)),
        cell(add<P2DCell>("cell", cell_params, mesh, soc0)),
        scale(add<PackScaler>("scale", double(n_series), double(n_parallel))),
        p(expose(scale.p, "p")),
        n(expose(scale.n, "n")) {
    connect(scale.a, cell.p);
    connect(scale.b, cell.n);
    // The pack as a whole, by its own names.
    alias("v", "scale.v");
    alias("i", "scale.i");
    alias("P", "scale.P");
    alias("soc", "cell.soc");
    alias("soc_solid_min", "cell.soc_solid_min");
    alias("soc_solid_max", "cell.soc_solid_max");
  }
  std::string type_name() const override { return "battery.ScaledPack"; }
  P2DCell& cell;
  PackScaler& scale;
  Port& p;
  Port& n;
};

// K individually modelled cells in series: cell0.n is the string's n,
// cell{k}.p - cell{k+1}.n, cell{K-1}.p is the string's p.
class SeriesString : public Composite {
 public:
  SeriesString(std::string name, const std::vector<CellParams>& cells, P2DMesh mesh = {}, double soc0 = 1.0)
      : Composite(std::move(name)) {
    if (cells.empty()) throw ModelError("SeriesString '" + this->name() + "' needs at least one cell");
    for (std::size_t k = 0; k < cells.size(); ++k)
      cells_.push_back(&add<P2DCell>(numbered("cell", k), cells[k], mesh, soc0));
    for (std::size_t k = 0; k + 1 < cells_.size(); ++k) connect(cells_[k]->p, cells_[k + 1]->n);
    p_ = &expose(cells_.back()->p, "p");
    n_ = &expose(cells_.front()->n, "n");
  }
  std::string type_name() const override { return "battery.SeriesString"; }
  SeriesString(std::string name, int count, const CellParams& c = smith_cell(), P2DMesh mesh = {}, double soc0 = 1.0)
      : SeriesString(std::move(name), std::vector<CellParams>(count > 0 ? count : 0, c), mesh, soc0) {}
  int size() const { return static_cast<int>(cells_.size()); }
  P2DCell& cell(int k) const { return *cells_.at(k); }
  Port& p() const { return *p_; }
  Port& n() const { return *n_; }

 private:
  std::vector<P2DCell*> cells_;
  Port* p_ = nullptr;
  Port* n_ = nullptr;
};

// K cell parameter sets around `base` with a reproducible manufacturing
// spread: plate area (capacity and resistance), anode solid diffusivity and
// contact resistance each multiplied by (1 + rel_spread z), z ~ N(0, 1)
// clipped to +-3, drawn from std::mt19937(seed). rel_spread = 0: K copies.
inline std::vector<CellParams> spread_cells(const CellParams& base, int count, double rel_spread, unsigned seed = 1) {
  std::vector<CellParams> out(count > 0 ? count : 0, base);
  if (rel_spread == 0.0) return out;
  std::mt19937 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  auto factor = [&] {
    double s = z(rng);
    s = s > 3 ? 3 : s < -3 ? -3 : s;
    return 1.0 + rel_spread * s;
  };
  for (auto& c : out) {
    c.area *= factor();
    c.neg.D_s *= factor();
    c.R_f *= factor();
  }
  return out;
}

// ------------------------------------------------------------ the paper's pack
// Di Domenico et al. 2010: "nominal voltage of 120 V", 50 A maximum, 10 Ah;
// the LQ controller uses v_batt = 103.9 V at SOC = 80 %. With the Smith OCV
// (3.7649 V at 80 %, 3.6244 V at 50 %) no integer series count meets both:
// 103.9 / 3.7649 = 27.6 cells, 120 / 3.6244 = 33.1 cells (docs/references/battery.md §4).
// Choice: 28 cells in series, 1 string, each cell the Smith cell (all four
// corrections) with the plate area scaled so that its cathode window holds
// exactly 10 Ah: A = 1.0452 m^2 x 10 / 6.0195 = 1.7364 m^2 (every other
// parameter, R_f in Ohm m^2 included, unchanged: resistances fall by the
// same factor, currents per m^2 at a given C-rate are the Smith cell's).
// Resulting numbers (tested in battery_pack_test.cpp):
//   pack OCV at 80 % SOC   28 x 3.76489 = 105.42 V  (paper 103.9 V: +1.5 %)
//   pack OCV at 50 % / 100 % / 0 %  101.48 / 108.98 / 94.62 V
//   capacity (cathode window) 10.00 Ah; 1C = 10 A; 50 A = 5C
//   28 x 4.3 V charge cut-off = 120.4 V, 28 x 2.8 V = 78.4 V discharge cut-off
// 28 is the nearest integer to 27.6; the residual 1.5 V at 80 % is the
// mismatch of the paper's own numbers. The "120 V nominal" is not an OCV of
// this chemistry at any SOC for 28 cells (the 100 % OCV is 109 V); it is
// closest to 28 x 4.3 V, the charge cut-off, which is noted as a coincidence,
// not a derivation. The LQ equilibrium should be computed from this pack's
// OCV table (pack_ocv_table()), not from the printed 103.9 V.
struct PackParams {
  CellParams cell;
  int n_series = 1, n_parallel = 1;
  double capacity_Ah() const { return n_parallel * window_capacity_Ah(cell.pos, cell.area); }
  double ocv(double soc) const { return n_series * ocv_at_soc(cell, soc); }
};

inline PackParams paper_pack() {
  PackParams pk;
  pk.cell = smith_cell();
  pk.cell.area *= 10.0 / window_capacity_Ah(pk.cell.pos, pk.cell.area);
  pk.cell.nominal_capacity_Ah = 10.0;
  pk.n_series = 28;
  pk.n_parallel = 1;
  return pk;
}

// Pack OCV table (n_series x the cell's), OcvPath as in ocv_table.hpp.
inline OcvTable pack_ocv_table(const PackParams& pk, OcvOptions o = {}) {
  o.n_series = pk.n_series;
  return make_ocv_table(pk.cell, o);
}

}  // namespace fchps::battery
