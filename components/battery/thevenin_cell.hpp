// A Thevenin equivalent-circuit cell: an open-circuit voltage that depends
// on the state of charge, a series resistance R0 and one R1-C1 pair (the
// first-order model of Plett, "Battery Management Systems", vol. 1, 2015,
// ch. 2; Hu, Li and Peng 2012 compare it with richer circuits):
//
//   dSOC/dt   = -I / (3600 Q)               Coulomb counting, Q in Ah
//   C1 dv1/dt = I - v1 / R1                 the polarisation of the R1-C1 pair
//   v         = OCV(SOC) - R0 I - v1        the terminal voltage p.v - n.v
//
// As every two-pin element (and as P2DCell), p.i flows into p and out of n;
// the discharge current is I = n.i = -p.i (I > 0 discharges). OCV(SOC) is a
// table on given SOC points, linear between them (a structural argument:
// ocv_soc, ocv_V). Outputs v, i, soc; observable P = v i. The run stops at
// the cut-offs v_min (discharge) and v_max (charge), as P2DCell's do. The
// SOC is a signal output, so a controller can read it.
// Constant current I from soc0 (v1 = 0): soc = soc0 - I t / (3600 Q),
// v1 = I R1 (1 - exp(-t / (R1 C1))); the unit test checks that.
#pragma once

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "fchps/components/electrical/one_port.hpp"

namespace fchps::battery {

class TheveninCell : public electrical::OnePort<TheveninCell> {
 public:
  TheveninCell(std::string name, std::vector<double> ocv_soc, std::vector<double> ocv_V, double capacity_Ah = 10.0)
      : OnePort(std::move(name)),
        soc_(std::move(ocv_soc)),
        ocv_(std::move(ocv_V)),
        Q(*this, "Q", capacity_Ah, "Ah", "capacity", Bounds::positive()),
        R0(*this, "R0", 5e-3, "Ohm", "series resistance", Bounds::non_negative()),
        R1(*this, "R1", 3e-3, "Ohm", "resistance of the R1-C1 pair", Bounds::positive()),
        C1(*this, "C1", 1e4, "F", "capacitance of the R1-C1 pair", Bounds::positive()),
        soc0(*this, "soc0", 1.0, "1", "initial state of charge", Bounds::range(0, 1)),
        v_min(*this, "v_min", 0.0, "V", "discharge cut-off: the run stops below it", Bounds::non_negative()),
        v_max(*this, "v_max", 1e9, "V", "charge cut-off: the run stops above it", Bounds::positive()) {
    if (soc_.size() < 2 || soc_.size() != ocv_.size())
      throw ModelError("Thevenin cell '" + this->name() + "': the OCV table needs at least two (soc, V) pairs of equal length");
    for (std::size_t k = 1; k < soc_.size(); ++k)
      if (!(soc_[k] > soc_[k - 1]))
        throw ModelError("Thevenin cell '" + this->name() + "': ocv_soc must increase strictly");
    observable("P", "W", "terminal power v i (discharge positive)", [this](const Reading& r) { return r(v) * r(i); });
  }
  std::string type_name() const override { return "battery.TheveninCell"; }
  bool constant_mass() const override { return true; }  // 3600 Q and C1

  RealOutput soc{*this, "soc", {.start = 1.0, .description = "state of charge (Coulomb counted), a signal"}};
  Var v1 = variable("v1", {.unit = "V", .nominal = 0.01, .description = "voltage across the R1-C1 pair"});
  Var v = variable("v", {.unit = "V", .nominal = 3.0, .description = "terminal voltage p.v - n.v"});
  Var i = variable("i", {.unit = "A", .nominal = 10.0, .description = "discharge current n.i"});

  // The open-circuit voltage, linear between the table's points and extended linearly beyond them.
  template <class T> T ocv(const T& s) const {
    const double x = value_of(s);
    std::size_t k = std::upper_bound(soc_.begin(), soc_.end(), x) - soc_.begin();
    k = std::clamp<std::size_t>(k, 1, soc_.size() - 1);
    const double slope = (ocv_[k] - ocv_[k - 1]) / (soc_[k] - soc_[k - 1]);
    return ocv_[k - 1] + slope * (s - soc_[k - 1]);
  }

  template <class T> void equations(Local<T>& e) const {
    const T I = e(n.i);
    e[coulomb] = 3600.0 * Q() * e.der(soc.y) + I;
    e[polarisation] = C1() * e.der(v1) - (I - e(v1) / R1());
    e[terminal] = across(e) - (ocv(e(soc.y)) - R0() * I - e(v1));
    e[voltage] = e(v) - across(e);
    e[current] = e(i) - I;
  }
  void start(double* x, double*) const override {
    x[soc.y.index] = soc0();
    x[v1.index] = 0.0;
    x[v.index] = ocv(soc0());
  }
  int root_count() const override { return 2; }
  void roots(const Local<double>& e, double* g) const override {
    g[0] = e(v) - v_min();
    g[1] = v_max() - e(v);
  }
  void on_event(EventContext& ctx) const override {
    std::ostringstream msg;
    msg << "Thevenin cell '" << path() << "': terminal voltage reached the "
        << (ctx.which == 0 ? "cut-off v_min = " : "charge cut-off v_max = ") << (ctx.which == 0 ? v_min() : v_max())
        << " V at t = " << ctx.t << " s (soc = " << ctx(soc.y) << ")";
    ctx.stop(msg.str());
  }

 private:
  std::vector<double> soc_, ocv_;
  Eq coulomb = equation("coulomb_counting"),
     polarisation = equation("polarisation"), terminal = equation("terminal"), voltage = equation("voltage"),
     current = equation("current");

 public:
  Parameter Q, R0, R1, C1, soc0, v_min, v_max;
};

}  // namespace fchps::battery
