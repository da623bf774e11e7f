#include "systems/sweep_mpi.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <thread>
#include <sstream>
#include <vector>

#include "systems/studies.hpp"
#include "systems/sweep.hpp"

namespace fchps {

namespace {

enum Tag : int { kWork = 1, kStop = 2, kRow = 3 };

void send_text(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

// Waits for a message by polling with short sleeps: a blocking probe spins
// a core in OpenMPI, which rank 0 would take from the workers.
std::string receive_text(int from, int tag, MPI_Status* status) {
  MPI_Status probe;
  for (int arrived = 0;;) {
    MPI_Iprobe(from, tag, MPI_COMM_WORLD, &arrived, &probe);
    if (arrived) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  int length = 0;
  MPI_Get_count(&probe, MPI_CHAR, &length);
  std::string text(static_cast<std::size_t>(length), '\0');
  MPI_Recv(text.data(), length, MPI_CHAR, probe.MPI_SOURCE, probe.MPI_TAG, MPI_COMM_WORLD, status);
  return text;
}

// The manifest's text from rank 0 to every rank (workers need no file access).
std::string broadcast_text(std::string text) {
  long long length = static_cast<long long>(text.size());
  MPI_Bcast(&length, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  text.resize(static_cast<std::size_t>(length));
  MPI_Bcast(text.data(), static_cast<int>(length), MPI_CHAR, 0, MPI_COMM_WORLD);
  return text;
}

void worker(const Manifest& m) {
  for (;;) {
    MPI_Status status;
    int index = -1;
    MPI_Recv(&index, 1, MPI_INT, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    if (status.MPI_TAG == kStop) return;
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    const SweepItem& item = m.items.at(static_cast<std::size_t>(index));
    std::string text;
    try {  // the master waits for this row: always send one
      nlohmann::json row = run_item(item);
      row["rank"] = rank;
      text = row.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    } catch (const std::exception& e) {
      text = nlohmann::json{{"id", item.id}, {"scenario", item.scenario}, {"status", "error"}, {"rank", rank},
                            {"message", std::string("worker: ") + e.what()}, {"figures", nlohmann::json::object()}}
                 .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
    send_text(text, 0, kRow);
  }
}

int master(const std::string& path, const Manifest& m, int size, std::ostream& log) {
  std::vector<int> pending;
  for (std::size_t k = 0; k < m.items.size(); ++k)
    if (const auto row = read_row(path, m.items[k].id); row.is_null() || !row_matches(row, m.items[k]))
      pending.push_back(static_cast<int>(k));
  log << "sweep mpi: " << pending.size() << " of " << m.items.size() << " scenarios to run on " << std::max(1, size - 1)
      << " worker(s)\n";
  std::size_t next = 0, done = 0;
  auto report = [&](const nlohmann::json& row) {
    write_row(path, row);
    ++done;
    log << "[" << done << "/" << pending.size() << "] " << row["id"].get<std::string>() << ": "
        << row["status"].get<std::string>() << " (rank " << row.value("rank", 0) << ")\n";
  };
  if (size == 1) {
    for (int k : pending) report(run_item(m.items[static_cast<std::size_t>(k)]));
  } else {
    int busy = 0;
    for (int w = 1; w < size; ++w) {
      if (next < pending.size()) {
        MPI_Send(&pending[next++], 1, MPI_INT, w, kWork, MPI_COMM_WORLD);
        ++busy;
      } else {
        MPI_Send(&busy, 1, MPI_INT, w, kStop, MPI_COMM_WORLD);  // nothing for it to do
      }
    }
    while (busy > 0) {
      MPI_Status status;
      const std::string text = receive_text(MPI_ANY_SOURCE, kRow, &status);
      report(nlohmann::json::parse(text));
      if (next < pending.size()) {
        MPI_Send(&pending[next++], 1, MPI_INT, status.MPI_SOURCE, kWork, MPI_COMM_WORLD);
      } else {
        MPI_Send(&busy, 1, MPI_INT, status.MPI_SOURCE, kStop, MPI_COMM_WORLD);
        --busy;
      }
    }
  }
  return merge_and_report(path, m, log, std::cerr);
}

}  // namespace

int sweep_mpi(const std::string& path, std::ostream& log) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  // Rank 0 reads and checks the manifest; a bad one stops every rank.
  std::string text, error;
  if (rank == 0) {
    try {
      std::ifstream in(path);
      if (!in) throw UsageError("cannot read manifest '" + path + "'");
      std::stringstream s;
      s << in.rdbuf();
      text = s.str();
      manifest_from_text(text, path);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  error = broadcast_text(error);
  if (!error.empty()) {
    if (rank == 0) throw UsageError(error);
    return 0;
  }
  text = broadcast_text(text);
  const Manifest m = manifest_from_text(text, path);
  if (rank == 0) return master(path, m, size, log);
  worker(m);
  return 0;
}

}  // namespace fchps
