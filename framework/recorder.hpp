// Writes chosen variables at the output times into a CSV file as they are
// produced (flushed at least every 0.2 s of wall time and when closed, or
// destroyed by a failure), so a failed run keeps all rows before the
// failure. Also keeps the rows in memory for callers that want them. A
// write that fails (a full disk) throws when it reaches the file, with the
// path and the operating system's reason: results are never lost silently.
#pragma once

#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fchps/framework/solver.hpp"

namespace fchps {

class Recorder : public Observer {
 public:
  // A column computed from the unknowns at each output (a power v i, the
  // extremes of a concentration field): post-processing, so the DAE gets
  // no extra rows and the Jacobian no dense ones.
  struct Derived {
    std::string name, unit;
    std::function<double(const double* y)> value;
  };
  // patterns: names or globs ("*", "c1.*", "r?.p.v") of variables and
  // observables (model.hpp); an unmatched pattern
  // is an error that lists close names. Empty path: memory only. Derived
  // columns follow the recorded variables.
  Recorder(const Assembly& assembly, const std::vector<std::string>& patterns, const std::string& csv_path = "",
           std::vector<Derived> derived = {});
  // Starts the CSV file (header, then any rows recorded so far); a run opens
  // it only when every check has passed, so a refused run leaves an earlier
  // file untouched.
  void write_csv(const std::string& path);
  // Flushes and closes the file, checking that every byte reached it.
  void close();

  void output(double t, const double* y, const double* yp) override;
  void event(double t, const std::string& description, const double* y) override;

  const std::vector<std::string>& names() const { return names_; }
  // The unit of each column, in the order of names() (as the CSV header writes them).
  std::vector<std::string> units() const;
  const std::vector<double>& times() const { return times_; }
  const std::vector<std::vector<double>>& rows() const { return rows_; }
  struct Event {
    double t;
    std::string description;
    std::vector<double> values;  // recorded columns just before the event
  };
  const std::vector<Event>& events() const { return events_; }
  // Column of a recorded name (throws if not recorded).
  std::vector<double> column(const std::string& name) const;
  bool has(const std::string& name) const;

 private:
  void fill(const double* y, double* row) const;
  const Assembly& assembly_;
  std::vector<std::string> names_;
  std::vector<int> index_;     // global unknown per recorded column, -1 for an observable
  std::vector<int> observed_;  // the observables, in column order
  std::vector<Derived> derived_;
  std::vector<double> times_;
  std::vector<std::vector<double>> rows_;
  std::vector<Event> events_;
  void write(const std::string& text, bool flush_now = false);
  static constexpr std::chrono::milliseconds kFlushInterval{200};
  std::chrono::steady_clock::time_point last_flush_{};
  void write_row(double t, const std::vector<double>& row);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv_{nullptr, &std::fclose};
  std::string csv_path_, line_;  // line_: a row's text, reused
};

}  // namespace fchps
