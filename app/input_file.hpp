// Input files (scenario and model files): human-edited TOML with the unit
// in each key name (`t_end_s = 500.0`, `power_W = [20e3, 25e3]`), flattened
// to leaves by dotted path ("run.t_end_s") with their line numbers. The
// leaves become GivenValues (framework/settings.hpp), so a key that no
// declaration reads is refused with its file and line; the reader's own
// accessors mark what they read too (reject_unused).
#pragma once

#include <map>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "fchps/framework/model.hpp"
#include "fchps/framework/settings.hpp"

namespace fchps {

// A ModelError, so the command line reports it like any other input mistake.
class InputFileError : public ModelError {
 public:
  using ModelError::ModelError;
};

class InputFile {
 public:
  // Read and parse errors read "<path>:<line>:<col>: <message>".
  static InputFile load(const std::string& path);
  static InputFile parse(const std::string& text, const std::string& source_name);

  const std::string& source() const { return source_; }

  // A leaf or a table ("ekf") with that path. Does not count as reading it.
  bool has(const std::string& key) const;
  // Required number (integers accepted): throws when missing or not a number.
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  // Required array of numbers.
  std::vector<double> numbers(const std::string& key) const;
  // An array of strings (empty if absent), and an array of arrays of strings
  // (`connect = [["a.p", "b.n"], ...]`), each inner array with its line.
  std::vector<std::string> texts(const std::string& key) const;
  std::vector<std::pair<std::vector<std::string>, int>> text_rows(const std::string& key) const;
  std::string text(const std::string& key, const std::string& fallback) const;
  bool flag(const std::string& key, bool fallback) const;
  // Source line of a leaf, 0 if absent; of a table: its first leaf's.
  int line(const std::string& key) const;
  // Every leaf's key, in file order.
  std::vector<std::string> keys() const;
  // Marks a leaf as read (its reader is elsewhere): give_to skips it.
  void take(const std::string& key) const { asked_.insert(key); }

  // Every scalar numeric leaf as ("section.name", value), in file order.
  std::vector<std::pair<std::string, double>> scalars() const;
  // Overrides a scalar numeric leaf (command-line --set); the key must exist.
  void set(const std::string& key, double value);
  // One error naming every leaf no accessor asked for, each with its line and
  // the closest of the names that were asked for.
  void reject_unused() const;

  // Every leaf not asked for by the accessors, as given values under
  // `prefix` with their origin "<source>:<line>". only_if_absent: keys
  // already given keep their values (an including file overrides a
  // sub-model's own).
  void give_to(GivenValues& given, const std::string& prefix = "", bool only_if_absent = false) const;

 private:
  // The document flattened to its leaves: the reader only ever needs leaves by
  // dotted path, and this keeps toml++ out of the header.
  using Rows = std::vector<std::pair<std::vector<std::string>, int>>;
  using Value = std::variant<std::monostate, double, std::vector<double>, std::string, bool, std::vector<std::string>,
                             Rows>;
  struct Entry {
    std::string key;
    int line = 0;
    Value value;  // monostate: a type no accessor reads (dates, mixed arrays, ...)
    bool integer = false;  // an integer literal
  };

  const Entry* find(const std::string& key) const;
  template <class T>
  const T* get(const std::string& key, const char* what) const;
  std::string at(int line) const;

  std::string source_;
  std::vector<Entry> entries_;  // in file order
  std::map<std::string, int> tables_;  // every table (empty ones too) and its header line
  // Every name an accessor asked for, present or not: marks entries as used and
  // is the did-you-mean list. Reading is logically const, hence mutable.
  mutable std::set<std::string> asked_;
};

}  // namespace fchps
