// The command line (CLI11): every verb with its options and its --help.
//   fchps list | types [TYPE] | info TARGET | run TARGET | sweep plan|run|merge|mpi | robustness | tune
// A TARGET is a scenario file, a model file or a built-in system (app/run.hpp).
#pragma once

#include <ostream>

namespace fchps {

// Runs the command line; returns the exit status (0 success, 1 a simulation
// failed or a sweep has failed or missing rows, 2 bad input). The MPI
// verbs (sweep mpi, tune --mpi) initialise and finalise MPI themselves.
int fchps_main(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace fchps
