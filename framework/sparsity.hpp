// A compressed sparse column (CSC) pattern: the structure of the DAE's
// Jacobian that KLU factors and the graph algorithms (structure.hpp) read.
#pragma once

#include <cstdint>
#include <vector>

namespace fchps {

struct SparsityPattern {
  int64_t rows = 0, cols = 0;
  std::vector<int64_t> colptr;  // size cols + 1
  std::vector<int64_t> rowind;  // size nnz, sorted within each column
  int64_t nnz() const { return static_cast<int64_t>(rowind.size()); }
  int64_t slot(int64_t row, int64_t col) const;  // -1 if structurally zero
};

}  // namespace fchps
