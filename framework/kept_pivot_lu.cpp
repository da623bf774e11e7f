#include "fchps/framework/kept_pivot_lu.hpp"

#include <algorithm>
#include <cmath>

namespace fchps {

namespace {
template <class T>
void size_at_least_one(std::vector<T>& v, SuiteSparse_long n) {  // klu_l_extract skips a part given a null array
  v.resize(static_cast<std::size_t>(std::max<SuiteSparse_long>(n, 1)));
}

// The positions 0..n-1 ordered by their levels (small non-negative
// integers), in the listed order within a level: a counting sort.
std::vector<std::int32_t> order_by_level(const std::vector<std::int32_t>& level) {
  std::vector<std::int32_t> begin(level.empty() ? 1 : *std::max_element(level.begin(), level.end()) + 2, 0);
  for (std::int32_t l : level) ++begin[l + 1];
  for (std::size_t l = 1; l < begin.size(); ++l) begin[l] += begin[l - 1];
  std::vector<std::int32_t> order(level.size());
  for (std::size_t i = 0; i < level.size(); ++i) order[begin[level[i]]++] = static_cast<std::int32_t>(i);
  return order;
}
}  // namespace

bool KeptPivotLU::capture(klu_l_symbolic* symbolic, klu_l_numeric* numeric, klu_l_common* common,
                          const SuiteSparse_long* Ap, const SuiteSparse_long* Ai, const double* Ax) {
  valid_ = false;
  if (!symbolic || !numeric || !common) return false;
  const SuiteSparse_long n = symbolic->n, nblocks = symbolic->nblocks;
  const SuiteSparse_long lnz = numeric->lnz, unz = numeric->unz, nzoff = numeric->nzoff;
  // Their values are recomputed unscaled below, but klu_l_extract gives a
  // part's pattern only with its values.
  size_at_least_one(lp_, n + 1), size_at_least_one(li_, lnz), size_at_least_one(lx_, lnz);
  size_at_least_one(up_, n + 1), size_at_least_one(ui_, unz), size_at_least_one(ux_, unz);
  size_at_least_one(fp_, n + 1), size_at_least_one(fi_, nzoff), size_at_least_one(fx_, nzoff);
  size_at_least_one(p_, n), size_at_least_one(q_, n), size_at_least_one(rs_, n), size_at_least_one(r_, nblocks + 1);
  if (!klu_l_extract(numeric, symbolic, lp_.data(), li_.data(), lx_.data(), up_.data(), ui_.data(), ux_.data(),
                     fp_.data(), fi_.data(), fx_.data(), p_.data(), q_.data(), rs_.data(), r_.data(), common))
    return false;

  // KLU leaves its row scale factors in pivotal order after a factorisation.
  row_weight_.assign(n, 1.0);
  if (numeric->Rs)
    for (SuiteSparse_long k = 0; k < n; ++k)
      if (rs_[k] > 0) row_weight_[k] = 1.0 / rs_[k];
  pivot_tolerance_ = common->tol;

  n_ = static_cast<Index>(n);
  block_begin_.assign(r_.begin(), r_.begin() + nblocks + 1);
  row_of_.assign(p_.begin(), p_.begin() + n);
  column_of_.assign(q_.begin(), q_.begin() + n);

  // klu_l_extract puts L's unit diagonal first in each column and U's
  // diagonal last; the entries between keep KLU's stored order (the
  // refactorisation computes them in that order, each final before use).
  l_begin_.assign(n + 1, 0), u_begin_.assign(n + 1, 0);
  l_row_.clear(), u_row_.clear();
  for (SuiteSparse_long k = 0; k < n; ++k) {
    if (lp_[k + 1] <= lp_[k] || li_[lp_[k]] != k || up_[k + 1] <= up_[k] || ui_[up_[k + 1] - 1] != k) return false;
    for (SuiteSparse_long p = lp_[k] + 1; p < lp_[k + 1]; ++p)
      l_row_.push_back(static_cast<Index>(li_[p]));
    for (SuiteSparse_long p = up_[k]; p < up_[k + 1] - 1; ++p)
      u_row_.push_back(static_cast<Index>(ui_[p]));
    l_begin_[k + 1] = static_cast<Index>(l_row_.size());
    u_begin_[k + 1] = static_cast<Index>(u_row_.size());
  }
  off_row_.assign(fi_.begin(), fi_.begin() + nzoff);
  // The solve's rows: row k's entries of the blocks above and of L (one
  // list: both are known when row k is reached in a block's forward pass),
  // and of U, with where each value lands from the column-ordered factors.
  std::vector<Index> lower_count(n + 1, 0), upper_count(n + 1, 0);
  for (Index row : l_row_) ++lower_count[row + 1];
  for (Index row : off_row_) ++lower_count[row + 1];
  for (Index row : u_row_) ++upper_count[row + 1];
  for (Index k = 0; k < n_; ++k) lower_count[k + 1] += lower_count[k], upper_count[k + 1] += upper_count[k];
  const std::vector<Index> lower_begin(lower_count), upper_begin(upper_count);
  std::vector<Index> lower_col(lower_begin[n]), upper_col(upper_begin[n]);
  std::vector<Index> off_to_row(off_row_.size());
  l_to_row_.assign(l_row_.size(), 0), u_to_row_.assign(u_row_.size(), 0);
  for (Index k = 0; k < n_; ++k) {
    for (SuiteSparse_long p = fp_[k]; p < fp_[k + 1]; ++p) {
      const Index at = lower_count[off_row_[p]]++;
      lower_col[at] = k, off_to_row[p] = at;
    }
    for (Index p = l_begin_[k]; p < l_begin_[k + 1]; ++p) {
      const Index at = lower_count[l_row_[p]]++;
      lower_col[at] = k, l_to_row_[p] = at;
    }
    for (Index p = u_begin_[k]; p < u_begin_[k + 1]; ++p) {
      const Index at = upper_count[u_row_[p]]++;
      upper_col[at] = k, u_to_row_[p] = at;
    }
  }

  // The solve as a list of row operations over two arrays in one, the
  // forward pass's values y (slot k) and the final x (slot n + k):
  //   w[target] = w[init] - sum of its entries' value w[slot],
  // times the pivot's reciprocal in a backward row: a forward row
  // y_k = b_k - its L entries' y_j and its entries' x_j above the diagonal
  // blocks (x of later blocks), a backward row x_k = (y_k - its U entries'
  // x_j) / u_kk, a singleton's two in one. Every slot is written once, so
  // the operations can run in any order that computes a slot before it is
  // read: by level (one more than the highest level among the slots an
  // operation reads).
  // By passes the solve is bound by latency, each row waiting on the one
  // before; sim1's 1 319 operations are only ~150 levels deep, and by
  // levels the operations that follow each other are independent and
  // overlap (sim1's solve 3.15 -> 2.2 us, BM_Sim1LinearAlgebra). Each
  // operation's arithmetic and its entries' order are those of the passes,
  // so the results are bit for bit the same.
  {
    std::vector<Index> block_of(n);
    for (Index block = 0; block + 1 < static_cast<Index>(block_begin_.size()); ++block)
      for (Index k = block_begin_[block]; k < block_begin_[block + 1]; ++k) block_of[k] = block;
    struct RowOp {
      Index k;
      bool forward;  // a forward row: row k's L and off-block entries into y_k; else into x_k
      bool lower;    // its entries: row k's L and off-block ones (forward, singleton) or its U ones
      Index level;
    };
    // The slot an entry of row op.k in column j reads: y_j for L within the block, else x_j.
    auto slot = [&](const RowOp& op, Index j) { return op.forward && block_of[j] == block_of[op.k] ? j : n_ + j; };
    auto entries = [&](const RowOp& op, Index& begin, Index& end) -> const std::vector<Index>& {
      const std::vector<Index>& row_begin = op.lower ? lower_begin : upper_begin;
      begin = row_begin[op.k], end = row_begin[op.k + 1];
      return op.lower ? lower_col : upper_col;
    };
    std::vector<RowOp> ops;
    std::vector<Index> level_of_slot(2 * n, 0);  // 0: b's, known at the start
    auto add_op = [&](Index k, bool forward, bool lower) {
      RowOp op{k, forward, lower, 0};
      Index begin, end, level = level_of_slot[k];  // y_k, or b_k
      const auto& col = entries(op, begin, end);
      for (Index q = begin; q < end; ++q) level = std::max(level, level_of_slot[slot(op, col[q])]);
      op.level = level + 1;
      level_of_slot[forward ? k : n_ + k] = op.level;
      ops.push_back(op);
    };
    for (Index block = static_cast<Index>(nblocks) - 1; block >= 0; --block) {
      const Index k1 = block_begin_[block], k2 = block_begin_[block + 1];
      if (k2 - k1 == 1) {
        if (upper_begin[k1 + 1] != upper_begin[k1]) return false;  // a singleton has no U entries
        add_op(k1, false, true);
        continue;
      }
      for (Index k = k1; k < k2; ++k) add_op(k, true, true);
      for (Index k = k2 - 1; k >= k1; --k) add_op(k, false, false);
    }
    std::vector<Index> op_level(ops.size());
    for (std::size_t i = 0; i < ops.size(); ++i) op_level[i] = ops[i].level;
    std::vector<RowOp> by_level;  // in the passes' order within a level
    for (Index i : order_by_level(op_level)) by_level.push_back(ops[i]);

    std::vector<Index> lower_at(lower_begin[n]), upper_at(upper_begin[n]);
    ops_.clear(), entry_slot_.clear();
    pivot_op_.assign(n, 0);
    for (const RowOp& op : by_level) {
      Index begin, end;
      const auto& col = entries(op, begin, end);
      for (Index q = begin; q < end; ++q) {
        (op.lower ? lower_at : upper_at)[q] = static_cast<Index>(entry_slot_.size());
        entry_slot_.push_back(slot(op, col[q]));
      }
      if (!op.forward) pivot_op_[op.k] = static_cast<Index>(ops_.size());
      ops_.push_back({op.k, op.forward ? op.k : n_ + op.k, static_cast<Index>(entry_slot_.size()),
                      op.forward ? Index{-1} : column_of_[op.k]});
    }
    op_scale_.assign(by_level.size(), 1.0);
    for (auto& at : off_to_row) at = lower_at[at];
    for (auto& at : l_to_row_) at = lower_at[at];
    for (auto& at : u_to_row_) at = upper_at[at];
  }

  // The refactorisation as a program on the solve's entries (and a slot
  // per pivot after them): A's entries copied to where their factors go
  // (the rest zero), then column by column KLU's left-looking updates
  // v(r,k) -= l(r,j) u(j,k), for the U entries j of column k in KLU's order,
  // the pivot's reciprocal, and L's column scaled by it. The same updates in
  // the same order as into a dense column: bit for bit the same factors,
  // without the dense column to fill, read back and clear, nor a second
  // copy of L by columns (sim1's refactorisation 7.4 -> 6.9 us).
  const Index entries = static_cast<Index>(entry_slot_.size());
  entry_value_.assign(entries + n, 0.0);
  std::vector<Index> inverse_row(n), where(n, -1);
  for (Index k = 0; k < n_; ++k) inverse_row[row_of_[k]] = k;
  // Column k's factor entries by pivotal row: its U entries, pivot, L entries.
  auto mark = [&](Index k, bool on) {
    for (Index up = u_begin_[k]; up < u_begin_[k + 1]; ++up) where[u_row_[up]] = on ? u_to_row_[up] : -1;
    where[k] = on ? entries + k : -1;
    for (Index p = l_begin_[k]; p < l_begin_[k + 1]; ++p) where[l_row_[p]] = on ? l_to_row_[p] : -1;
  };
  // A's columns: an entry above its diagonal block is the next off-diagonal
  // slot, in KLU's layout; the others land on their factor.
  scatter_entry_.clear(), scatter_to_.clear(), off_entry_.clear(), off_destination_.clear(), singletons_.clear();
  std::vector<Index> level(n, 0), columns;  // the columns of blocks of more than one
  Index slot = 0;
  for (SuiteSparse_long block = 0; block < nblocks; ++block) {
    const Index k1 = block_begin_[block], k2 = block_begin_[block + 1];
    for (Index k = k1; k < k2; ++k) {
      mark(k, true);
      const SuiteSparse_long col = column_of_[k];
      for (SuiteSparse_long p = Ap[col]; p < Ap[col + 1]; ++p) {
        const Index row = inverse_row[Ai[p]];
        const bool off = row < k1 && slot < nzoff;
        if (off && off_row_[slot] != row) return false;  // not KLU's layout: leave it to KLU
        if (!off && (row < k1 || where[row] < 0)) return false;
        (off ? off_entry_ : scatter_entry_).push_back(static_cast<Index>(p));
        (off ? off_destination_ : scatter_to_).push_back(off ? off_to_row[slot++] : where[row]);
      }
      mark(k, false);
      if (k2 - k1 == 1) {
        singletons_.push_back(k);
        continue;
      }
      // Its level: one more than the highest among the columns whose L it applies.
      for (Index up = u_begin_[k]; up < u_begin_[k + 1]; ++up) level[k] = std::max(level[k], level[u_row_[up]]);
      ++level[k];
      columns.push_back(k);
    }
  }
  if (slot != nzoff) return false;
  // The updates column by column, the columns by level (in the blocks'
  // order within one): columns that follow each other are independent and
  // overlap (sim1's refactorisation 6.9 -> 5.5 us; in KLU's order each
  // waits on the one before).
  {
    std::vector<Index> column_level(columns.size()), by_level;
    for (std::size_t c = 0; c < columns.size(); ++c) column_level[c] = level[columns[c]];
    for (Index c : order_by_level(column_level)) by_level.push_back(columns[c]);
    columns.swap(by_level);
  }
  std::size_t update_count = 0;
  for (Index k : columns)
    for (Index up = u_begin_[k]; up < u_begin_[k + 1]; ++up)
      update_count += l_begin_[u_row_[up] + 1] - l_begin_[u_row_[up]];
  columns_.clear(), updates_.clear();
  columns_.reserve(columns.size()), updates_.reserve(update_count);
  for (Index k : columns) {
    mark(k, true);
    for (Index up = u_begin_[k]; up < u_begin_[k + 1]; ++up)
      for (Index p = l_begin_[u_row_[up]]; p < l_begin_[u_row_[up] + 1]; ++p) {
        if (where[l_row_[p]] < 0) return false;  // fill outside the column's pattern: not KLU's factors
        updates_.push_back({where[l_row_[p]], l_to_row_[p], u_to_row_[up]});
      }
    mark(k, false);
    columns_.push_back({k, static_cast<Index>(updates_.size())});
  }
  solve_work_.assign(2 * n, 0.0);
  valid_ = true;
  return refactor(Ax);
}

bool KeptPivotLU::refactor(const double* Ax, bool check_pivots) {
  if (!valid_) return false;
  double* __restrict v = entry_value_.data();
  const std::size_t pivot = entry_slot_.size();  // pivot k's slot is v[pivot + k]
  std::fill(entry_value_.begin(), entry_value_.end(), 0.0);
  for (std::size_t e = 0; e < off_entry_.size(); ++e) v[off_destination_[e]] = Ax[off_entry_[e]];
  for (std::size_t e = 0; e < scatter_entry_.size(); ++e) v[scatter_to_[e]] = Ax[scatter_entry_[e]];
  for (Index k : singletons_) {  // its pivot: A's entry in the block, if it has one
    if (v[pivot + k] == 0.0) return fail_on_pivot();  // KLU's refactorisation would pass it on to the solve
    op_scale_[pivot_op_[k]] = 1.0 / v[pivot + k];
  }
  const Update* __restrict update = updates_.data();
  Index u = 0;
  for (const Column& column : columns_) {
    const Index k = column.k;
    for (; u < column.updates_end; ++u) v[update[u].to] -= v[update[u].l] * v[update[u].u];
    const double ukk = v[pivot + k];
    if (ukk == 0.0) return fail_on_pivot();
    if (check_pivots) {
      double largest = 0.0;
      for (Index p = l_begin_[k]; p < l_begin_[k + 1]; ++p)
        largest = std::max(largest, std::abs(v[l_to_row_[p]]) * row_weight_[l_row_[p]]);
      if (std::abs(ukk) * row_weight_[k] < pivot_tolerance_ * largest) return fail_on_pivot();
    }
    const double inverse = 1.0 / ukk;
    op_scale_[pivot_op_[k]] = inverse;
    for (Index p = l_begin_[k]; p < l_begin_[k + 1]; ++p) v[l_to_row_[p]] *= inverse;
  }
  return true;
}

bool KeptPivotLU::fail_on_pivot() {
  valid_ = false;
  return false;
}

// Where the solve falls in its 4 KB page decided its speed on this host. With
// its loops aligned to 32 bytes and the function to 64, the same code took
// 2.15 or 2.63 us on sim1's matrix from one build to the next, whatever the
// heap layout (stop 31: an unrelated print added to capture() was enough to
// switch). At the start of a page it took 2.09-2.18 us in the three builds
// tried (an unrelated function added before it for the third).
#if defined(__GNUC__)
#define FCHPS_PAGE_ALIGNED __attribute__((aligned(4096)))
#else
#define FCHPS_PAGE_ALIGNED
#endif
FCHPS_PAGE_ALIGNED void KeptPivotLU::solve(const double* b, double* out) {
  double* __restrict w = solve_work_.data();
  const Index* __restrict row_of = row_of_.data();
  for (Index k = 0; k < n_; ++k) w[k] = b[row_of[k]];  // b read whole first: out may be b
  const RowOperation* __restrict op = ops_.data();
  const RowOperation* const last = op + ops_.size();
  const double* __restrict scale = op_scale_.data();
  const Index* __restrict slot = entry_slot_.data();
  const double* __restrict value = entry_value_.data();
  Index q = 0;
  for (; op != last; ++op, ++scale) {
    double sum = w[op->init];
    for (const Index e = op->end; q < e; ++q) sum -= value[q] * w[slot[q]];
    if (op->output >= 0) {
      sum *= *scale;
      out[op->output] = sum;
    }
    w[op->target] = sum;
  }
}

}  // namespace fchps
