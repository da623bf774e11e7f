// Scenario files: human-edited TOML with the unit in each key name
// (`t_end_s = 500.0`, `power_W = [20e3, 25e3]`). The reader asks for keys by
// dotted path ("run.t_end_s"); every key it never asks for is reported by
// reject_unused(), so a typo or a key written without its unit is an error
// with a line number instead of a silently ignored setting.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "framework/model.hpp"

namespace fchps {

// A ModelError, so the command line reports it like any other input mistake.
class ScenarioFileError : public ModelError {
 public:
  using ModelError::ModelError;
};

class ScenarioFile {
 public:
  // Read and parse errors read "<path>:<line>:<col>: <message>".
  static ScenarioFile load(const std::string& path);
  static ScenarioFile parse(const std::string& text, const std::string& source_name);

  const std::string& source() const { return source_; }

  // A leaf or a table ("ekf") with that path. Does not count as reading it.
  bool has(const std::string& key) const;
  // Required number (integers accepted): throws when missing or not a number.
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  // Required array of numbers.
  std::vector<double> numbers(const std::string& key) const;
  std::string text(const std::string& key, const std::string& fallback) const;
  bool flag(const std::string& key, bool fallback) const;
  // Source line of a leaf, 0 if absent.
  int line(const std::string& key) const;

  // Every scalar numeric leaf as ("section.name", value), in file order.
  std::vector<std::pair<std::string, double>> scalars() const;
  // Overrides a scalar numeric leaf (command-line --set); the key must exist.
  void set(const std::string& key, double value);
  // One error naming every leaf no accessor asked for, each with its line and
  // the closest of the names that were asked for.
  void reject_unused() const;

 private:
  // The document flattened to its leaves: the reader only ever needs leaves by
  // dotted path, and this keeps toml++ out of the header.
  using Value = std::variant<std::monostate, double, std::vector<double>, std::string, bool>;
  struct Entry {
    std::string key;
    int line = 0;
    Value value;  // monostate: a type no accessor reads (dates, mixed arrays, ...)
  };

  const Entry* find(const std::string& key) const;
  template <class T>
  const T* get(const std::string& key, const char* what) const;
  std::string at(int line) const;

  std::string source_;
  std::vector<Entry> entries_;  // in file order
  // Every name an accessor asked for, present or not: marks entries as used and
  // is the did-you-mean list. Reading is logically const, hence mutable.
  mutable std::set<std::string> asked_;
};

}  // namespace fchps
