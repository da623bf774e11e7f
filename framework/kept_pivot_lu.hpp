// The pivots of one KLU factorisation, copied out of KLU (klu_l_extract),
// then refactorised on the same pivots and solved by loops of our own.
//
// Why: a run refactorises and solves the same small pattern thousands of
// times (sim1: ~900 refactorisations and ~5 100 solves of a 760-unknown
// system whose factors hold ~3 700 entries). KLU's own refactorisation
// re-checks the input and recomputes its row scaling with range checks at
// every call, and both of its loops divide: by the row scale and by each
// pivot, in the solve too. At this size the divisions were most of the time.
// Here KLU chooses the pivots (scaled partial pivoting, at capture); on those
// fixed pivots the factors are recomputed from A unscaled (a row scaling only
// changes round-off once the pivots are fixed: the factors of DA are D L D^-1
// and D U) and the pivots' reciprocals are kept, so a solve multiplies and
// never divides. The refactorisation is a program of KLU's own updates,
// worked out at the capture, straight on the solve's storage; the solve runs
// by rows: each unknown's sum stays in a register, where KLU's sweep by
// columns waits on each update through memory. Both run by levels of their
// dependencies, so that columns and rows which follow each other are
// independent and overlap in the processor. The results agree with KLU's
// to round-off, not bit for bit.
//
// capture() after every factorisation with partial pivoting; refactor()
// reports a zero pivot so that the caller can factor afresh. Internal to the
// framework; the hot calls do not allocate.
#pragma once

#include <klu.h>

#include <cstdint>
#include <vector>

namespace fchps {

class KeptPivotLU {
 public:
  // Copies the pivots and the pattern of the factors of `numeric` (factored
  // from the matrix with column pointers Ap, row indices Ai and values Ax,
  // n columns), prepares the scatter of that pattern and refactorises Ax on
  // them. False (and not valid) if KLU cannot extract them or a pivot is 0.
  bool capture(klu_l_symbolic* symbolic, klu_l_numeric* numeric, klu_l_common* common, const SuiteSparse_long* Ap,
               const SuiteSparse_long* Ai, const double* Ax);
  // The factors of new values Ax on the captured pattern and pivots. False
  // on a zero pivot, a singleton block's included (then not valid until the
  // next capture). With check_pivots, also false where a pivot would fail
  // KLU's own threshold test (|u_kk| below its tolerance times the column's
  // largest entry, rows scaled as at the capture): the pivot sequence has
  // gone stale for these values.
  bool refactor(const double* Ax, bool check_pivots = false);
  // x = A^-1 b with the current factors; x may be b.
  void solve(const double* b, double* x);

  bool valid() const { return valid_; }
  void invalidate() { valid_ = false; }

 private:
  using Index = std::int32_t;
  bool fail_on_pivot();
  bool valid_ = false;
  Index n_ = 0;
  std::vector<Index> block_begin_;     // the block triangular form's blocks, nblocks + 1
  std::vector<Index> row_of_;          // pivotal row k <- row row_of_[k] of A (KLU's Pnum)
  std::vector<Index> column_of_;       // pivotal column k <- column column_of_[k] of A (KLU's Q)
  // The pattern of L without its unit diagonal, of U without its diagonal
  // and of the blocks above the diagonal blocks, by pivotal column, in
  // KLU's order.
  std::vector<Index> l_begin_, l_row_, u_begin_, u_row_, off_row_;
  std::vector<double> row_weight_;  // 1 / KLU's scale factor of each pivotal row, for check_pivots
  double pivot_tolerance_ = 1e-3;   // KLU's (common->tol) at the capture
  // The solve as row operations in the order they run (capture() says
  // how), on slots of a work array of 2n (y_k at k, x_k at n + k): each
  // op's slot read first and slot written, the end of its stretch of
  // entries, the column of `out` it finalises (-1 for a forward row) and
  // its scale (the pivot's reciprocal, written by refactor() through
  // pivot_op_; a forward row's is not used); the entries' slots and values,
  // then a slot for each pivot u_kk. l_to_row_, u_to_row_: where each entry
  // of L and U by columns lands among the entries.
  struct RowOperation {
    Index init, target, end, output;
  };
  std::vector<RowOperation> ops_;
  std::vector<Index> entry_slot_, pivot_op_;
  std::vector<double> op_scale_, entry_value_;
  std::vector<Index> l_to_row_, u_to_row_;
  // The refactorisation's program on entry_value_: A's entries in the
  // diagonal blocks and above them, each with where it lands; the 1x1
  // blocks; the other columns in order, each with the end of its updates
  // entry[to] -= entry[l] * entry[u].
  std::vector<Index> scatter_entry_, scatter_to_, off_entry_, off_destination_, singletons_;
  struct Column {
    Index k, updates_end;
  };
  struct Update {
    Index to, l, u;
  };
  std::vector<Column> columns_;
  std::vector<Update> updates_;
  std::vector<double> solve_work_;
  // klu_l_extract's outputs, kept sized.
  std::vector<SuiteSparse_long> lp_, li_, up_, ui_, fp_, fi_, p_, q_, r_;
  std::vector<double> lx_, ux_, fx_, rs_;
};

}  // namespace fchps
