#include "fchps/app/parallel_verbs.hpp"

#include <mpi.h>

#include <iostream>

#include "fchps/app/run.hpp"
#include "fchps/app/sweep_mpi.hpp"

namespace fchps {

extern "C" int fchps_parallel_tune(std::ostream& out, const TuneOptions& options, bool mpi, int argc, char** argv) {
  TuneOptions o = options;
  if (!mpi) {
    tune(o, out);
    return 0;
  }
  MPI_Init(&argc, &argv);
  WorkerPool pool;
  if (pool.is_master()) {
    o.batch = [&pool](const std::vector<SweepItem>& items, const RowCallback& on_row) { pool.run(items, on_row); };
    try {
      tune(o, out);
    } catch (...) {
      pool.stop();
      MPI_Finalize();
      throw;
    }
    pool.stop();
  } else {
    pool.serve();
  }
  MPI_Finalize();
  return 0;
}

extern "C" int fchps_parallel_sweep_mpi(std::ostream& out, std::ostream& err, const std::string& path, int argc,
                                        char** argv) {
  MPI_Init(&argc, &argv);
  int status = 0;
  try {
    status = sweep_mpi(path, out);
  } catch (const UsageError&) {  // a bad manifest: rank 0 has let the workers go already
    MPI_Finalize();
    throw;
  } catch (const std::exception& e) {
    // Other ranks may be waiting for this one: stop them all rather than hang.
    err << "fchps: sweep mpi: " << e.what() << std::endl;
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  MPI_Finalize();
  return status;
}

}  // namespace fchps
