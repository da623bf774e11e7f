// Dual numbers as an Eigen scalar, and the matrix exponential of a dual matrix.
//
// With NumTraits declared, Eigen's dense products, LLT and triangular solves
// run on Dual<N> unchanged (they only need +, -, *, /, sqrt and comparisons).
// The exponential is the exception: Eigen's Pade approximant is written for
// float and double only, so matrix_exp differentiates it instead, lane by
// lane, with the Frechet derivative of exp from one exponential of a block
// matrix (Mathias 1996; Higham, Functions of Matrices, 2008, eq. 3.16):
//   exp([[X, E], [0, X]]) = [[exp(X), L(X, E)], [0, exp(X)]].
#pragma once

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include <limits>

#include "fchps/framework/dual.hpp"

namespace Eigen {

template <int N, class T>
struct NumTraits<fchps::Dual<N, T>> : GenericNumTraits<fchps::Dual<N, T>> {
  using Real = fchps::Dual<N, T>;
  using NonInteger = fchps::Dual<N, T>;
  using Nested = fchps::Dual<N, T>;
  using Literal = fchps::Dual<N, T>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = N + 1,
    AddCost = N + 1,
    MulCost = 2 * N + 1,
  };
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real dummy_precision() { return Real(1e-12); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static int digits10() { return std::numeric_limits<double>::digits10; }
};

// Dual op double and double op Dual give a Dual (the double promotes).
template <int N, class T, typename Op>
struct ScalarBinaryOpTraits<fchps::Dual<N, T>, double, Op> {
  using ReturnType = fchps::Dual<N, T>;
};
template <int N, class T, typename Op>
struct ScalarBinaryOpTraits<double, fchps::Dual<N, T>, Op> {
  using ReturnType = fchps::Dual<N, T>;
};

}  // namespace Eigen

namespace fchps {

// The values of a matrix of duals (or the matrix itself for double).
template <class Derived>
Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> values_of(
    const Eigen::MatrixBase<Derived>& M) {
  return M.unaryExpr([](const typename Derived::Scalar& s) { return value_of(s); });
}

// Every value and every derivative lane finite.
template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& M) {
  using std::isfinite;
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j)
      if (!isfinite(M(i, j))) return false;
  return true;
}

template <int R>
Eigen::Matrix<double, R, R> matrix_exp(const Eigen::Matrix<double, R, R>& M) {
  return M.exp();
}

// exp(M) for M = X + sum_k E_k eps_k: exp(X) + sum_k L(X, E_k) eps_k, exact
// to first order in every lane. A lane whose E_k is zero costs nothing.
template <int N, int R>
Eigen::Matrix<Dual<N>, R, R> matrix_exp(const Eigen::Matrix<Dual<N>, R, R>& M) {
  static_assert(R != Eigen::Dynamic, "matrix_exp on duals: fixed sizes only");
  const Eigen::Matrix<double, R, R> X = values_of(M);
  const Eigen::Matrix<double, R, R> expX = X.exp();
  Eigen::Matrix<Dual<N>, R, R> result;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < R; ++j) result(i, j) = Dual<N>(expX(i, j));
  Eigen::Matrix<double, 2 * R, 2 * R> block = Eigen::Matrix<double, 2 * R, 2 * R>::Zero();
  block.template topLeftCorner<R, R>() = X;
  block.template bottomRightCorner<R, R>() = X;
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<double, R, R> E;
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < R; ++j) E(i, j) = M(i, j).d[k];
    if (E.isZero(0.0)) continue;
    block.template topRightCorner<R, R>() = E;
    const Eigen::Matrix<double, R, R> L = block.exp().template topRightCorner<R, R>();
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < R; ++j) result(i, j).d[k] = L(i, j);
  }
  return result;
}

}  // namespace fchps
