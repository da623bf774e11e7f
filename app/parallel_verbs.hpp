// The verbs that need pagmo2 or MPI (fchps tune, fchps sweep mpi), in their
// own library, libfchps_parallel: the program loads it only when one of them
// runs, so the other verbs start without loading and initialising pagmo2,
// OpenMPI, hwloc, TBB and boost (about two thirds of the start-up time).
// Programs that link the library call these directly.
#pragma once

#include <ostream>
#include <string>

#include "fchps/app/tune.hpp"

namespace fchps {

// Unmangled, so that the program finds them by name in the library it opens.
// `fchps tune`; with mpi (under mpirun) rank 0 runs the algorithm and the
// other ranks run each generation's scenarios. Returns the exit status.
extern "C" int fchps_parallel_tune(std::ostream& out, const TuneOptions& options, bool mpi, int argc, char** argv);
// `fchps sweep mpi M.json` on every rank. Returns the exit status.
extern "C" int fchps_parallel_sweep_mpi(std::ostream& out, std::ostream& err, const std::string& manifest, int argc,
                                        char** argv);

}  // namespace fchps
