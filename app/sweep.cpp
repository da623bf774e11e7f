#include "fchps/app/sweep.hpp"

#include "fchps/app/files.hpp"
#include "fchps/framework/text.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace fchps {

namespace {

[[noreturn]] void bad_manifest(const std::string& path, const std::string& what) {
  throw UsageError(path + ": " + what);
}

// A field of a JSON object with the type we expect, or an error naming it.
const json& field(const json& j, const char* key, json::value_t type, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw UsageError(where + ": missing \"" + key + "\"");
  const bool ok = it->type() == type || (type == json::value_t::number_unsigned && it->is_number_integer() &&
                                         it->get<long long>() >= 0);
  if (!ok) throw UsageError(where + ": \"" + key + "\" has the wrong type (" + it->type_name() + ")");
  return *it;
}

std::string host_name() {
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  return host;
}

}  // namespace

json sets_object(const KeyValues& sets) {
  json j = json::object();
  for (const auto& [k, v] : sets) j[k] = v;
  return j;
}

bool row_matches(const json& row, const SweepItem& item) {
  return row.value("scenario", "") == item.scenario && row.value("sets", json()) == sets_object(item.sets) &&
         row.value("version", "") == code_version();
}

std::string stable_id(const std::string& text) {
  std::string id;
  for (char ch : text) {
    if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.') id += ch;
    else if (ch == '-') id += "m";
    else if (ch == '+') id += "p";
    else if (ch == '%') id += "pct";
    else if (ch == '=' || ch == ' ' || ch == ',' || ch == '/') {
      if (!id.empty() && id.back() != '_') id += '_';
    }
  }
  while (!id.empty() && id.back() == '_') id.pop_back();
  return id.empty() ? "item" : id;
}

std::string sweep_stem(const std::string& manifest_path) {
  fs::path p(manifest_path);
  return (p.parent_path() / p.stem()).string();
}
std::string rows_dir(const std::string& manifest_path) { return sweep_stem(manifest_path) + ".rows"; }
std::string row_path(const std::string& manifest_path, const std::string& id) {
  return (fs::path(rows_dir(manifest_path)) / (id + ".json")).string();
}
std::string merged_csv_path(const std::string& manifest_path) { return sweep_stem(manifest_path) + ".csv"; }

json item_json(const SweepItem& it) {
  json sets = json::array();
  for (const auto& [k, v] : it.sets) sets.push_back({k, v});
  return {{"id", it.id}, {"scenario", it.scenario}, {"sets", sets}, {"seed", it.seed}, {"tags", it.tags}};
}

SweepItem item_from_json(const json& e, const std::string& where) {
  if (!e.is_object()) bad_manifest(where, "expected an object");
  SweepItem it;
  it.id = field(e, "id", json::value_t::string, where).get<std::string>();
  if (it.id.empty() || stable_id(it.id) != it.id) bad_manifest(where, "id '" + it.id + "' is not file-name safe");
  it.scenario = field(e, "scenario", json::value_t::string, where).get<std::string>();
  for (const json& kv : field(e, "sets", json::value_t::array, where)) {
    if (!kv.is_array() || kv.size() != 2 || !kv[0].is_string() || !kv[1].is_string())
      bad_manifest(where, "\"sets\" entries must be [\"key\", \"value\"] pairs of strings");
    it.sets.emplace_back(kv[0].get<std::string>(), kv[1].get<std::string>());
  }
  it.seed = field(e, "seed", json::value_t::number_unsigned, where).get<std::uint64_t>();
  if (e.contains("tags")) it.tags = e["tags"];
  return it;
}

void write_manifest(const Manifest& m, const std::string& path) {
  json j = {{"study", m.study}, {"version", m.version}, {"meta", m.meta}, {"items", json::array()}};
  for (const SweepItem& it : m.items) j["items"].push_back(item_json(it));
  const fs::path p(path);
  if (!p.parent_path().empty()) fs::create_directories(p.parent_path());
  write_file_atomically(path, j.dump(1) + "\n");
}

Manifest read_manifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("cannot read manifest '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return manifest_from_text(text.str(), path);
}

// JSON nested deeper than any manifest or row is: refused before the
// (recursive) parser sees it, so a hand-made file cannot overflow the stack.
static bool shallow_json(const std::string& text, int max_depth = 64) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (in_string) {
      if (c == '\\') ++k;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return false;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

Manifest manifest_from_text(const std::string& text, const std::string& path) {
  json j;
  if (!shallow_json(text)) bad_manifest(path, "nested deeper than 64 levels: not a manifest");
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    bad_manifest(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) bad_manifest(path, "expected a JSON object");
  Manifest m;
  m.study = field(j, "study", json::value_t::string, path).get<std::string>();
  m.version = field(j, "version", json::value_t::string, path).get<std::string>();
  if (j.contains("meta")) m.meta = j["meta"];
  const json& items = field(j, "items", json::value_t::array, path);
  std::set<std::string> ids;
  for (std::size_t k = 0; k < items.size(); ++k) {
    SweepItem it = item_from_json(items[k], path + ": items[" + std::to_string(k) + "]");
    if (!ids.insert(it.id).second)
      bad_manifest(path + ": items[" + std::to_string(k) + "]", "id '" + it.id + "' appears twice");
    m.items.push_back(std::move(it));
  }
  return m;
}

void check_items(const Manifest& m) {
  for (const SweepItem& item : m.items) {
    try {
      check_run({item.scenario, item.sets, {}, ""});
    } catch (const std::exception& e) {
      throw UsageError("scenario '" + item.id + "' of the plan: " + e.what());
    }
  }
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json run_item(const SweepItem& item) {
  json row = {{"id", item.id},           {"scenario", item.scenario}, {"seed", item.seed},
              {"tags", item.tags},       {"version", code_version()}, {"sets", sets_object(item.sets)},
              {"host", host_name()}};
  try {
    const RunOutcome r = run_scenario({item.scenario, item.sets, {}, ""});
    row["status"] = r.status;
    row["message"] = r.message;
    row["stop_reason"] = r.stop_reason;
    row["t_reached"] = number_or_null(r.t_reached);
    row["stats"] = solver_stats_json(r.stats);
    json figures = json::object();
    for (const auto& [k, v] : r.figures) figures[k] = number_or_null(v);
    row["figures"] = figures;
  } catch (const std::exception& e) {
    row["status"] = "error";  // the request itself was bad: a key, a value, a scenario
    row["message"] = e.what();
    row["figures"] = json::object();
  }
  return row;
}

void run_items(const std::vector<SweepItem>& items, const RowCallback& on_row) {
  for (std::size_t k = 0; k < items.size(); ++k) on_row(k, run_item(items[k]));
}

void write_row(const std::string& manifest_path, const json& row) {
  const std::string id = row.at("id").get<std::string>();
  fs::create_directories(rows_dir(manifest_path));
  // Invalid UTF-8 in a message must not lose the row: replace it.
  write_file_atomically(row_path(manifest_path, id), row.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
}

json read_row(const std::string& manifest_path, const std::string& id) {
  std::ifstream in(row_path(manifest_path, id));
  if (!in) return nullptr;
  std::stringstream text;
  text << in.rdbuf();
  if (!shallow_json(text.str())) return nullptr;  // not a row of ours: run again
  try {
    json j = json::parse(text.str());
    if (j.is_object() && j.value("id", "") == id && j.contains("status") && j["status"].is_string() &&
        j.value("figures", json::object()).is_object())
      return j;
  } catch (const json::exception&) {
  }
  return nullptr;  // unreadable rows are run again
}

std::vector<std::size_t> shard_items(std::size_t count, int shard, int shards) {
  std::vector<std::size_t> out;
  for (std::size_t k = static_cast<std::size_t>(shard); k < count; k += static_cast<std::size_t>(shards))
    out.push_back(k);
  return out;
}

std::pair<int, int> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  int i = -1, n = 0;
  try {
    std::size_t used_i = 0, used_n = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    i = std::stoi(text.substr(0, slash), &used_i);
    n = std::stoi(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw UsageError("--shard expects i/n with 0 <= i < n (e.g. --shard 0/4), got '" + text + "'");
  }
  if (n < 1 || i < 0 || i >= n)
    throw UsageError("--shard " + text + ": need 0 <= i < n (Slurm: --array=0-" + std::to_string(std::max(n, 1) - 1) +
                     ")");
  return {i, n};
}

ShardReport run_shard(const std::string& manifest_path, const Manifest& m, int shard, int shards,
                      const std::function<void(const std::string&)>& log) {
  ShardReport rep;
  for (std::size_t k : shard_items(m.items.size(), shard, shards)) {
    const SweepItem& item = m.items[k];
    const json stored = read_row(manifest_path, item.id);
    if (!stored.is_null() && row_matches(stored, item)) {
      ++rep.skipped;
      if (stored["status"] != "ok") ++rep.failed;
      continue;
    }
    if (!stored.is_null()) log(numbered("[", k + 1) + "/" + std::to_string(m.items.size()) + "] " + item.id +
                               ": its row is from another plan or code version; running it again");
    const json row = run_item(item);
    write_row(manifest_path, row);
    ++rep.ran;
    const std::string status = row["status"].get<std::string>();
    if (status != "ok") ++rep.failed;
    std::ostringstream line;
    line << "[" << k + 1 << "/" << m.items.size() << "] " << item.id << ": " << status;
    if (row.contains("stats")) line << ", " << row["stats"]["wall_time_s"].get<double>() << " s";
    if (status != "ok") line << " (" << row["message"].get<std::string>() << ")";
    log(line.str());
  }
  return rep;
}

namespace {

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch == '\n' ? ' ' : ch);
    return q + "\"";
  }
  if (v.is_number_float()) return json_number(v.get<double>());
  return v.dump();
}

// Column names in first-seen order.
void add_keys(std::vector<std::string>& keys, const json& object) {
  if (!object.is_object()) return;
  for (const auto& [k, v] : object.items())
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
}

}  // namespace

MergeReport merge_sweep(const std::string& manifest_path, const Manifest& m) {
  MergeReport rep;
  for (const SweepItem& item : m.items) {
    json row = read_row(manifest_path, item.id);
    if (row.is_null() || !row_matches(row, item)) {
      const char* why = row.is_null() ? "no row file: not run yet"
                                      : "its row is from another plan or code version: run its shard again";
      row = {{"id", item.id},          {"scenario", item.scenario}, {"seed", item.seed},
             {"tags", item.tags},      {"sets", sets_object(item.sets)}, {"status", "missing"},
             {"message", why},         {"figures", json::object()}};
      ++rep.missing;
    } else if (row["status"] != "ok") {
      ++rep.failed;
    }
    rep.rows.push_back(std::move(row));
  }
  std::vector<std::string> tags, sets, stats, figures;
  for (const json& r : rep.rows) {
    add_keys(tags, r.value("tags", json::object()));
    add_keys(sets, r.value("sets", json::object()));
    add_keys(stats, r.value("stats", json::object()));
    add_keys(figures, r.value("figures", json::object()));
  }
  std::ostringstream out;
  out << "id,scenario,status,seed,version,host";
  for (const auto& k : tags) out << ",tag." << k;
  for (const auto& k : sets) out << ",set." << k;
  for (const auto& k : stats) out << "," << k;
  for (const auto& k : figures) out << "," << k;
  out << ",message\n";
  for (const json& r : rep.rows) {
    out << csv_cell(r["id"]) << "," << csv_cell(r["scenario"]) << "," << csv_cell(r["status"]) << ","
        << csv_cell(r["seed"]) << "," << csv_cell(r.value("version", json())) << ","
        << csv_cell(r.value("host", json()));
    auto put = [&](const char* group, const std::vector<std::string>& keys) {
      const json g = r.value(group, json::object());
      for (const auto& k : keys) out << "," << (g.contains(k) ? csv_cell(g[k]) : std::string());
    };
    put("tags", tags);
    put("sets", sets);
    put("stats", stats);
    put("figures", figures);
    out << "," << csv_cell(r.value("message", json(""))) << "\n";
  }
  write_file_atomically(merged_csv_path(manifest_path), out.str());
  return rep;
}

}  // namespace fchps
