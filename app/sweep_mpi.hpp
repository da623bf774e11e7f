// MPI front-end of the sweep runner: dynamic master/worker scheduling.
// Rank 0 hands one scenario at a time (the item itself, as JSON) to the next
// idle worker and receives its row back, so only rank 0 needs the files;
// each worker builds its own model and solver memory per scenario. A slow
// scenario holds up one worker only. With a single rank, rank 0 runs the
// items itself.
//
//   mpirun -np N fchps sweep mpi M.json     a whole manifest (rows already on disk are skipped)
//   mpirun -np N fchps tune --mpi ...       each generation of the tuning as a batch
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "fchps/app/sweep.hpp"

namespace fchps {

// Call between MPI_Init and MPI_Finalize.
class WorkerPool {
 public:
  WorkerPool();
  bool is_master() const { return rank_ == 0; }
  int workers() const { return size_ - 1; }
  // Rank 0: runs the items on the workers (or itself, without workers) and
  // hands each row to on_row as it arrives, in completion order.
  void run(const std::vector<SweepItem>& items, const RowCallback& on_row);
  // Rank 0: tells every worker to leave serve().
  void stop();
  // Workers: run what rank 0 sends until it says stop. A worker always
  // answers, with an "error" row if the run threw.
  void serve();

 private:
  int rank_ = 0, size_ = 1;
};

// `fchps sweep mpi M.json` on every rank. Returns the exit status on rank 0
// (0 all rows ok, 1 some failed or missing) and 0 on workers.
int sweep_mpi(const std::string& manifest_path, std::ostream& log);

}  // namespace fchps
