// Robertson's chemical kinetics as a three-unknown DAE, exactly as the
// SUNDIALS example idaRoberts_klu (v6.4.1): a solver-plumbing reference.
//   y1' = -0.04 y1 + 1e4 y2 y3
//   y2' =  0.04 y1 - 1e4 y2 y3 - 3e7 y2^2
//   0   =  y1 + y2 + y3 - 1
// Roots: g1 = y1 - 1e-4, g2 = y3 - 0.01.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::reference {

class Robertson : public Atomic<Robertson> {
 public:
  explicit Robertson(std::string name) : Atomic(std::move(name)) {}
  std::string type_name() const override { return "reference.Robertson"; }
  Var y1 = variable("y1", {.start = 1.0, .start_der = -0.04, .abs_tol = 1e-8});
  Var y2 = variable("y2", {.start = 0.0, .start_der = 0.04, .abs_tol = 1e-6});
  Var y3 = variable("y3", {.start = 0.0, .start_der = 0.0, .abs_tol = 1e-6});

  template <class T> void equations(Local<T>& e) const {
    const T r1 = -0.04 * e(y1) + 1.0e4 * e(y2) * e(y3);
    e[kinetics1] = r1 - e.der(y1);
    e[kinetics2] = -r1 - 3.0e7 * e(y2) * e(y2) - e.der(y2);
    e[mass] = e(y1) + e(y2) + e(y3) - 1.0;
  }
  int root_count() const override { return 2; }
  void roots(const Local<double>& e, double* g) const override {
    g[0] = e(y1) - 1.0e-4;
    g[1] = e(y3) - 0.01;
  }

 private:
  Eq kinetics1 = equation("kinetics1"), kinetics2 = equation("kinetics2"), mass = equation("mass");
};

}  // namespace fchps::reference
