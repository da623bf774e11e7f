// Performance output of docs/references/fuel-cell.md §1.12: oxygen excess ratio lambda_O2 = W_O2,ca,in / W_O2,rct.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::fuelcell {

// lambda = W_in / W_rct, regularised as W_in W_rct / (W_rct^2 + eps^2) so that
// it stays finite (0) at zero current; eps = 1e-9 kg/s, 2e-7 of W_O2,rct at 10 A.
class OxygenExcessRatio : public Atomic<OxygenExcessRatio> {
 public:
  explicit OxygenExcessRatio(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "fuelcell.OxygenExcessRatio"; }
  RealInput W_in{*this, "W_in"}, W_rct{*this, "W_rct"};
  RealOutput lambda{*this, "lambda", {.unit = "1", .nominal = 2.0}};
  template <class T> void equations(Local<T>& e) const {
    const T r = e(W_rct.u);
    e[output] = e(lambda.y) - e(W_in.u) * r / (r * r + 1e-18);
  }

 private:
  Eq output = equation("output");
};

}  // namespace fchps::fuelcell
