// The 2-D heat equation u_t = u_xx + u_yy on the unit square, M x M grid,
// central differences, u = 0 on the boundary as algebraic equations: the
// SUNDIALS example idaHeat2D_klu (v6.4.1). One component with M^2 local
// unknowns; its 5-point stencil is found by tracing and coloured, so the
// AD Jacobian costs a handful of sweeps, not M^2.
#pragma once

#include "fchps/framework/model.hpp"

namespace fchps::reference {

class Heat2D : public Atomic<Heat2D> {
 public:
  Heat2D(std::string name, int m)
      : Atomic(std::move(name)),
        m_(m),
        u(variable_array("u", m * m, {.nominal = 1.0, .abs_tol = 1e-8, .sign = Sign::NonNegative})),
        heat(equation_array("heat", m * m)) {
    if (m < 3) throw ModelError("Heat2D '" + this->name() + "': the grid needs m >= 3");
  }
  std::string type_name() const override { return "reference.Heat2D"; }
  int grid() const { return m_; }

  template <class T> void equations(Local<T>& e) const {
    const double dx = 1.0 / (m_ - 1), coeff = 1.0 / (dx * dx);
    for (int j = 0; j < m_; ++j)
      for (int i = 0; i < m_; ++i) {
        const int k = j * m_ + i;
        if (i == 0 || j == 0 || i == m_ - 1 || j == m_ - 1) {
          e[heat[k]] = e(u[k]);  // boundary: u = 0
        } else {
          const T laplacian = coeff * (e(u[k - 1]) + e(u[k + 1]) + e(u[k - m_]) + e(u[k + m_]) - 4.0 * e(u[k]));
          e[heat[k]] = e.der(u[k]) - laplacian;
        }
      }
  }
  // 16 x (1-x) y (1-y) inside; a wrong boundary guess (0.1) on purpose, for
  // the consistent initialisation to correct, as in the SUNDIALS example.
  void start(double* x, double*) const override {
    const double dx = 1.0 / (m_ - 1);
    for (int j = 0; j < m_; ++j)
      for (int i = 0; i < m_; ++i) {
        const bool boundary = i == 0 || j == 0 || i == m_ - 1 || j == m_ - 1;
        x[u[j * m_ + i].index] = boundary ? 0.1 : 16.0 * dx * i * (1 - dx * i) * dx * j * (1 - dx * j);
      }
  }

 private:
  int m_;
 public:
  VarArray u;
 private:
  EqArray heat;
};

}  // namespace fchps::reference
