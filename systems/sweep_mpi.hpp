// `mpirun -np N fchps sweep mpi manifest.json`: dynamic master/worker
// scheduling of a sweep. Rank 0 hands out one scenario at a time to the
// next idle worker and writes the rows the workers send back (so only rank
// 0 needs the output directory); each worker builds its own model and
// solver memory per scenario. With one rank, rank 0 runs everything itself.
// Rows already on disk are skipped, as in `sweep run`.
#pragma once

#include <ostream>
#include <string>

namespace fchps {

// Call between MPI_Init and MPI_Finalize (main does both). Returns the exit
// status on rank 0 (0 all rows ok, 1 some failed or missing) and 0 on workers.
int sweep_mpi(const std::string& manifest_path, std::ostream& log);

}  // namespace fchps
