#include "fchps/app/sweep_mpi.hpp"

#include <mpi.h>

#include <chrono>
#include <iostream>
#include <thread>

#include "fchps/app/studies.hpp"

namespace fchps {

namespace {

enum Tag : int { kWork = 1, kStop = 2, kRow = 3 };

std::string dump(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

void send_text(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

// Waits for a message by polling with short sleeps: a blocking receive spins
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

}  // namespace

// A worker's error row carries only the error; the master knows the rest.
nlohmann::json complete_row(nlohmann::json row, const SweepItem& item) {
  const nlohmann::json known = {{"id", item.id},     {"scenario", item.scenario}, {"sets", sets_object(item.sets)},
                                {"seed", item.seed}, {"tags", item.tags},         {"version", code_version()}};
  for (const auto& [key, value] : known.items())
    if (!row.contains(key)) row[key] = value;
  return row;
}

WorkerPool::WorkerPool() {
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

void WorkerPool::run(const std::vector<SweepItem>& items, const RowCallback& on_row) {
  if (size_ == 1) return run_items(items, on_row);
  std::vector<std::size_t> running(static_cast<std::size_t>(size_), 0);  // item of each busy worker
  std::size_t next = 0;
  int busy = 0;
  auto hand_out = [&](int worker) {
    running[static_cast<std::size_t>(worker)] = next;
    nlohmann::json work = item_json(items[next]);
    work["index"] = next++;
    send_text(dump(work), worker, kWork);
    ++busy;
  };
  for (int w = 1; w < size_ && next < items.size(); ++w) hand_out(w);
  while (busy > 0) {
    MPI_Status status;
    const nlohmann::json row = nlohmann::json::parse(receive_text(MPI_ANY_SOURCE, kRow, &status));
    --busy;
    const std::size_t k = running[static_cast<std::size_t>(status.MPI_SOURCE)];
    on_row(k, complete_row(row, items[k]));
    if (next < items.size()) hand_out(status.MPI_SOURCE);
  }
}

void WorkerPool::stop() {
  for (int w = 1; w < size_; ++w) send_text("", w, kStop);
}

void WorkerPool::serve() {
  for (;;) {
    MPI_Status status;
    const std::string text = receive_text(0, MPI_ANY_TAG, &status);
    if (status.MPI_TAG == kStop) return;
    std::string row;
    try {
      const SweepItem item = item_from_json(nlohmann::json::parse(text), "work from rank 0");
      nlohmann::json r = run_item(item);
      r["rank"] = rank_;
      row = dump(r);
    } catch (const std::exception& e) {  // rank 0 waits for this answer: always send one
      nlohmann::json r = {{"status", "error"}, {"rank", rank_}, {"message", std::string("worker: ") + e.what()},
                          {"figures", nlohmann::json::object()}};
      try {
        r["id"] = nlohmann::json::parse(text).value("id", "");
      } catch (const std::exception&) {
      }
      row = dump(r);
    }
    send_text(row, 0, kRow);
  }
}

int sweep_mpi(const std::string& path, std::ostream& log) {
  WorkerPool pool;
  if (!pool.is_master()) {
    pool.serve();
    return 0;
  }
  Manifest m;
  try {
    m = read_manifest(path);
  } catch (...) {
    pool.stop();  // nothing to do: let the workers go before reporting
    throw;
  }
  std::vector<SweepItem> pending;
  for (const SweepItem& item : m.items)
    if (const auto row = read_row(path, item.id); row.is_null() || !row_matches(row, item)) pending.push_back(item);
  log << "sweep mpi: " << pending.size() << " of " << m.items.size() << " scenarios to run on "
      << (pool.workers() > 0 ? pool.workers() : 1) << " worker(s)\n";
  std::size_t done = 0;
  pool.run(pending, [&](std::size_t k, const nlohmann::json& row) {
    write_row(path, row);
    log << "[" << ++done << "/" << pending.size() << "] " << pending[k].id << ": " << row.value("status", "?")
        << " (rank " << row.value("rank", 0) << ")" << std::endl;
  });
  pool.stop();
  return merge_and_report(path, m, log, std::cerr);
}

}  // namespace fchps
