// Engine-agnostic, file-based sweeps: a manifest lists scenario runs with
// stable ids; any number of workers (shards of a Slurm job array, GNU
// parallel, MPI ranks, one process) run their share and write one row file
// per scenario; merge joins the rows in plan order. A row file appears
// atomically (written aside, then renamed), so a killed worker loses only
// the scenario it was running and a restart skips every finished one.
//
//   manifest.json          the plan (study, version, items)
//   manifest.rows/<id>.json one row per finished scenario (ok, failed or error)
//   manifest.csv           the merged table (merge), one line per planned item
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fchps/app/run.hpp"

namespace fchps {

struct SweepItem {
  std::string id;        // stable, file-name safe, unique in the manifest
  std::string scenario;  // a scenario name `fchps list` knows
  KeyValues sets;        // `--set` overrides of this run
  std::uint64_t seed = 0;
  nlohmann::json tags = nlohmann::json::object();  // study labels (parameter, variation, generation, ...)
};

struct Manifest {
  std::string study;    // robustness | grid | tune | ...
  std::string version;  // code version that planned it
  nlohmann::json meta = nlohmann::json::object();
  std::vector<SweepItem> items;
};

// Reading checks every field and names the bad one; ids must be unique.
void write_manifest(const Manifest& manifest, const std::string& path);
Manifest read_manifest(const std::string& path);
Manifest manifest_from_text(const std::string& text, const std::string& source);
// One item as the manifest writes it, and back (UsageError naming `where` and the field).
nlohmann::json item_json(const SweepItem& item);
SweepItem item_from_json(const nlohmann::json& j, const std::string& where);

// Where a manifest's rows and merged table live (beside it): M.json -> M.
std::string sweep_stem(const std::string& manifest_path);
std::string rows_dir(const std::string& manifest_path);
std::string row_path(const std::string& manifest_path, const std::string& id);
std::string merged_csv_path(const std::string& manifest_path);

// A file-name safe id from free text ("c_smax_p -20%" -> "c_smax_p_m20pct").
std::string stable_id(const std::string& text);

// check_run for every item (UsageError naming the item's id): planning
// refuses a bad key or value before anything is written or run.
void check_items(const Manifest& manifest);

// Runs one item and returns its row; never throws: bad input is a row with
// status "error", a solver failure one with status "failed", both with the message.
nlohmann::json run_item(const SweepItem& item);

// Runs a batch of items and hands each row (with the item's index) to a
// callback as it is ready: serially here (run_items), or on MPI workers
// (WorkerPool::run in sweep_mpi.hpp). The tuner evaluates each generation so.
using RowCallback = std::function<void(std::size_t, const nlohmann::json&)>;
using BatchRunner = std::function<void(const std::vector<SweepItem>&, const RowCallback&)>;
void run_items(const std::vector<SweepItem>& items, const RowCallback& on_row);

// Writes a row atomically (temporary file, then rename).
void write_row(const std::string& manifest_path, const nlohmann::json& row);
// The row of an item if its file exists and parses, else null.
nlohmann::json read_row(const std::string& manifest_path, const std::string& id);
// A stored row counts for an item only if it is this very run: the same
// scenario, the same settings and the same code version. A row of another
// plan under the same id (or of older code) is run again, never reused.
bool row_matches(const nlohmann::json& row, const SweepItem& item);
// An item's `--set` overrides as a JSON object (how rows record them).
nlohmann::json sets_object(const KeyValues& sets);
// A finite number, or null (JSON has no NaN or infinity).
nlohmann::json number_or_null(double v);

// The items of shard i of n (0 <= i < n): every n-th item from the i-th, so
// the shards' union is the plan and no item is in two shards.
std::vector<std::size_t> shard_items(std::size_t item_count, int shard, int shards);
// "i/n" -> (i, n), with a message naming the flag on bad input.
std::pair<int, int> parse_shard(const std::string& text);

struct ShardReport {
  int ran = 0, skipped = 0, failed = 0;  // failed: rows of the shard (new or kept) that are not ok
};
// Runs the shard's items that have no matching row yet; `log` receives one line per item.
ShardReport run_shard(const std::string& manifest_path, const Manifest& manifest, int shard, int shards,
                      const std::function<void(const std::string&)>& log);

struct MergeReport {
  std::vector<nlohmann::json> rows;  // plan order; a missing item is a row with status "missing"
  int missing = 0, failed = 0;
};
// Joins the rows in plan order and writes merged_csv_path(manifest_path).
MergeReport merge_sweep(const std::string& manifest_path, const Manifest& manifest);

}  // namespace fchps
