// Graph algorithms on the sparsity pattern: column colouring for compressed
// Jacobians, and maximum matching for structural singularity diagnosis.
#pragma once

#include <cstdint>
#include <vector>

#include "fchps/framework/sparsity.hpp"

namespace fchps {

// Greedy distance-2 colouring (Curtis-Powell-Reid): columns that share a row
// get different colours. rows_of[c] lists the rows of column c.
std::vector<int32_t> greedy_column_coloring(int rows, const std::vector<std::vector<int32_t>>& rows_of,
                                            int32_t* color_count);

struct StructureDiagnosis {
  bool ok = true;
  int structural_rank = 0;
  std::vector<int> free_variables;       // under-determined block (unmatched columns first)
  std::vector<int> redundant_equations;  // over-determined block (unmatched rows first)
};
// Maximum bipartite matching of equations to unknowns (Dulmage-Mendelsohn
// coarse blocks from the unmatched rows and columns).
StructureDiagnosis diagnose_structure(const SparsityPattern& incidence);

}  // namespace fchps
