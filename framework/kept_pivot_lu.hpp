// The factors of one KLU factorisation, copied out of KLU (klu_l_extract)
// into plain compressed columns, then refactorised on the same pivots and
// solved by loops of our own.
//
// Why: a run refactorises and solves the same small pattern thousands of
// times (sim1: ~900 refactorisations and ~4 600 solves of a 760-unknown
// system whose factors hold ~4 500 entries). KLU's own refactorisation
// re-checks the input and recomputes its row scaling with range checks at
// every call, and its packed storage costs pointer arithmetic per column;
// at this size those were most of the work. The loops here do the same
// arithmetic as KLU's (the block triangular form, the row scaling, each
// product and division in KLU's order, on KLU's stored entry order), so the
// results are bit-identical to klu_l_refactor and klu_l_solve.
//
// Pivoting stays KLU's: capture() after every factorisation with partial
// pivoting; refactor() reports a zero pivot so that the caller can factor
// afresh. Internal to the framework; the hot calls do not allocate.
#pragma once

#include <klu.h>

#include <cstdint>
#include <vector>

namespace fchps {

class KeptPivotLU {
 public:
  // Copies the factors of `numeric` (factored from the matrix with column
  // pointers Ap and row indices Ai, n columns) and prepares the scatter of
  // that pattern. False (and not valid) if KLU cannot extract them.
  bool capture(klu_l_symbolic* symbolic, klu_l_numeric* numeric, klu_l_common* common, const SuiteSparse_long* Ap,
               const SuiteSparse_long* Ai);
  // The factors of new values Ax on the captured pattern and pivots, with
  // the row scaling recomputed as KLU's refactorisation does. False on a
  // zero pivot, a singleton block's included (then not valid until the
  // next capture).
  bool refactor(const double* Ax);
  // x = A^-1 b with the current factors; x may be b.
  void solve(const double* b, double* x);

  bool valid() const { return valid_; }
  void invalidate() { valid_ = false; }

 private:
  using Index = std::int32_t;
  bool fail_on_zero_pivot();
  bool valid_ = false;
  Index n_ = 0;
  int scale_ = 0;                      // KLU's: 0 none, 1 row sums, 2 row maxima
  std::vector<Index> block_begin_;     // the block triangular form's blocks, nblocks + 1
  std::vector<Index> row_of_;          // pivotal row k <- row row_of_[k] of A (KLU's Pnum)
  std::vector<Index> column_of_;       // pivotal column k <- column column_of_[k] of A (KLU's Q)
  std::vector<double> row_scale_;      // in pivotal row order
  // L without its unit diagonal, U without its diagonal (kept apart), and
  // the blocks above the diagonal blocks, by pivotal column, in KLU's order.
  std::vector<Index> l_begin_, l_row_, u_begin_, u_row_, off_row_;
  std::vector<double> l_value_, u_value_, u_diagonal_, off_value_;
  struct Column {
    Index k, begin, end;  // pivotal column k: entries begin..end-1
  };
  std::vector<Column> l_columns_, off_columns_;             // the solve's non-empty columns
  std::vector<Index> block_l_columns_, block_off_columns_;  // their ranges by block
  // The scatter of A's entries by pivotal column: A's entry, its pivotal
  // row, and its slot among the off-diagonal entries (-1: in the block).
  std::vector<Index> scatter_begin_, scatter_entry_, scatter_row_, scatter_off_;
  std::vector<Index> pivotal_row_of_entry_;  // A's entries in A's order (the row scaling)
  std::vector<Index> inverse_row_;           // capture()'s: pivotal row of each row of A
  std::vector<double> work_;                 // refactor()'s, zero between calls
  std::vector<double> solve_work_;
  // klu_l_extract's outputs, kept sized.
  std::vector<SuiteSparse_long> lp_, li_, up_, ui_, fp_, fi_, p_, q_, r_;
  std::vector<double> lx_, ux_, fx_, rs_;
};

}  // namespace fchps
