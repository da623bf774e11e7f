#include "fchps/framework/structure.hpp"

#include <algorithm>
#include <numeric>

namespace fchps {

int64_t SparsityPattern::slot(int64_t row, int64_t col) const {
  const auto first = rowind.begin() + colptr[col], last = rowind.begin() + colptr[col + 1];
  const auto it = std::lower_bound(first, last, row);
  return (it != last && *it == row) ? it - rowind.begin() : -1;
}

namespace {

// Greedy colouring of the columns in the given order: each takes the
// smallest colour no column sharing a row with it has.
std::vector<int32_t> color_in_order(const std::vector<std::vector<int32_t>>& rows_of,
                                    const std::vector<std::vector<int32_t>>& cols_of, const std::vector<int32_t>& order,
                                    int32_t* color_count) {
  std::vector<int32_t> color(rows_of.size(), -1);
  std::vector<int32_t> mark;  // mark[k] == c: colour k is taken by a neighbour of c
  int32_t used = 0;
  for (int32_t c : order) {
    for (int32_t r : rows_of[c])
      for (int32_t other : cols_of[r])
        if (color[other] >= 0) {
          if (static_cast<int32_t>(mark.size()) <= color[other]) mark.resize(color[other] + 1, -1);
          mark[color[other]] = c;
        }
    int32_t k = 0;
    while (k < static_cast<int32_t>(mark.size()) && mark[k] == c) ++k;
    color[c] = k;
    used = std::max(used, k + 1);
  }
  *color_count = used;
  return color;
}

}  // namespace

// The columns in their own order, then largest first (most entries in the
// rows they share, the classic ordering heuristic): the fewer colours win,
// the own order on a tie. Fewer colours are fewer AD sweeps.
std::vector<int32_t> greedy_column_coloring(int rows, const std::vector<std::vector<int32_t>>& rows_of,
                                            int32_t* color_count) {
  const int cols = static_cast<int>(rows_of.size());
  std::vector<std::vector<int32_t>> cols_of(rows);
  for (int c = 0; c < cols; ++c)
    for (int32_t r : rows_of[c]) cols_of[r].push_back(c);
  std::vector<int32_t> order(cols);
  std::iota(order.begin(), order.end(), 0);
  std::vector<int32_t> color = color_in_order(rows_of, cols_of, order, color_count);
  std::vector<int64_t> degree(cols, 0);
  for (int c = 0; c < cols; ++c)
    for (int32_t r : rows_of[c]) degree[c] += static_cast<int64_t>(cols_of[r].size()) - 1;
  std::stable_sort(order.begin(), order.end(), [&](int32_t p, int32_t q) { return degree[p] > degree[q]; });
  int32_t largest_first_count = 0;
  std::vector<int32_t> largest_first = color_in_order(rows_of, cols_of, order, &largest_first_count);
  if (largest_first_count < *color_count) {
    *color_count = largest_first_count;
    color = std::move(largest_first);
  }
  return color;
}

StructureDiagnosis diagnose_structure(const SparsityPattern& p) {
  const int rows = static_cast<int>(p.rows), cols = static_cast<int>(p.cols);
  std::vector<std::vector<int>> cols_of(rows);
  for (int c = 0; c < cols; ++c)
    for (int64_t k = p.colptr[c]; k < p.colptr[c + 1]; ++k) cols_of[p.rowind[k]].push_back(c);

  // Augmenting paths from each row (iterative DFS), after a greedy start.
  std::vector<int> row_match(rows, -1), col_match(cols, -1);
  for (int r = 0; r < rows; ++r)
    for (int c : cols_of[r])
      if (col_match[c] < 0) {
        col_match[c] = r;
        row_match[r] = c;
        break;
      }
  std::vector<int> visited(cols, -1), stack_row, stack_pos, parent_col(rows, -1);
  for (int start = 0; start < rows; ++start) {
    if (row_match[start] >= 0) continue;
    stack_row.assign(1, start);
    stack_pos.assign(1, 0);
    bool found = false;
    while (!stack_row.empty() && !found) {
      const int r = stack_row.back();
      int& pos = stack_pos.back();
      if (pos >= static_cast<int>(cols_of[r].size())) {
        stack_row.pop_back();
        stack_pos.pop_back();
        continue;
      }
      const int c = cols_of[r][pos++];
      if (visited[c] == start) continue;
      visited[c] = start;
      if (col_match[c] < 0) {
        // Flip the path: every row on the stack takes the column it came through.
        int col = c;
        for (int level = static_cast<int>(stack_row.size()) - 1; level >= 0; --level) {
          const int rr = stack_row[level];
          const int previous = row_match[rr];
          row_match[rr] = col;
          col_match[col] = rr;
          col = previous;
        }
        found = true;
      } else {
        stack_row.push_back(col_match[c]);
        stack_pos.push_back(0);
      }
    }
  }

  StructureDiagnosis d;
  d.structural_rank = static_cast<int>(std::count_if(row_match.begin(), row_match.end(), [](int c) { return c >= 0; }));
  d.ok = d.structural_rank == rows && rows == cols;
  if (d.ok) return d;
  // Under-determined block: columns reachable from unmatched columns.
  std::vector<char> seen_col(cols, 0), seen_row(rows, 0);
  std::vector<int> queue;
  for (int c = 0; c < cols; ++c)
    if (col_match[c] < 0) {
      seen_col[c] = 1;
      queue.push_back(c);
      d.free_variables.push_back(c);
    }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int c = queue[q];
    for (int64_t k = p.colptr[c]; k < p.colptr[c + 1]; ++k) {
      const int r = static_cast<int>(p.rowind[k]);
      const int next = row_match[r];
      if (next >= 0 && !seen_col[next]) {
        seen_col[next] = 1;
        queue.push_back(next);
        d.free_variables.push_back(next);
      }
    }
  }
  // Over-determined block: rows reachable from unmatched rows.
  queue.clear();
  for (int r = 0; r < rows; ++r)
    if (row_match[r] < 0) {
      seen_row[r] = 1;
      queue.push_back(r);
      d.redundant_equations.push_back(r);
    }
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (int c : cols_of[queue[q]]) {
      const int next = col_match[c];
      if (next >= 0 && !seen_row[next]) {
        seen_row[next] = 1;
        queue.push_back(next);
        d.redundant_equations.push_back(next);
      }
    }
  return d;
}

}  // namespace fchps
