#include "fchps/framework/recorder.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "fchps/framework/text.hpp"

namespace fchps {

Recorder::Recorder(const Assembly& assembly, const std::vector<std::string>& patterns, const std::string& csv_path,
                   std::vector<Derived> derived)
    : assembly_(assembly), derived_(std::move(derived)) {
  const auto& u = assembly.unknowns();
  for (const auto& pattern : patterns) {
    bool matched = false;
    for (int k = 0; k < assembly.size(); ++k) {
      // Match on the primary name or any alias; record under the matched name.
      std::vector<std::string> names{u[k].name};
      names.insert(names.end(), u[k].aliases.begin(), u[k].aliases.end());
      for (const auto& name : names) {
        if (!glob_match(pattern, name)) continue;
        matched = true;
        if (std::find(names_.begin(), names_.end(), name) == names_.end()) {
          names_.push_back(name);
          index_.push_back(k);
        }
        if (pattern.find_first_of("*?") != std::string::npos) break;  // globs: one column per unknown
      }
    }
    for (int k = 0; k < static_cast<int>(assembly.observables().size()); ++k) {
      const auto& o = assembly.observables()[k];
      if (!glob_match(pattern, o.name)) continue;
      matched = true;
      if (std::find(names_.begin(), names_.end(), o.name) == names_.end()) {
        names_.push_back(o.name);
        observed_.push_back(k);
        index_.push_back(-1);
      }
    }
    if (!matched) {
      std::string msg = "record: no variable or observable matches '" + pattern + "'";
      auto known = assembly.all_names();
      for (const auto& o : assembly.observables()) known.push_back(o.name);
      const auto near = close_matches(pattern, known);
      if (!near.empty()) msg += "; did you mean " + join_names(near) + "?";
      throw ModelError(msg);
    }
  }
  for (const auto& d : derived_) {
    if (std::find(names_.begin(), names_.end(), d.name) != names_.end())
      throw ModelError("record: derived column '" + d.name + "' repeats a recorded name");
    names_.push_back(d.name);
  }
  if (!csv_path.empty()) write_csv(csv_path);
}

// A row is flushed when kFlushInterval has passed since the last flush, and
// close() flushes the rest: a file being watched grows as the run goes,
// without a system call for each of a run's thousand rows (sim1: 1 001 of
// them were ~2 % of its whole process). A write that fails throws when it
// reaches the file.
void Recorder::write(const std::string& text, bool flush_now) {
  errno = 0;
  bool written = std::fwrite(text.data(), 1, text.size(), csv_.get()) == text.size();
  const auto now = std::chrono::steady_clock::now();
  if (written && (flush_now || now - last_flush_ >= kFlushInterval)) {
    written = std::fflush(csv_.get()) == 0;
    last_flush_ = now;
  }
  if (!written) throw std::runtime_error("cannot write '" + csv_path_ + "': " + std::strerror(errno ? errno : EIO));
}

void Recorder::write_csv(const std::string& path) {
  errno = 0;
  csv_.reset(std::fopen(path.c_str(), "w"));
  if (!csv_) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno ? errno : EIO));
  csv_path_ = path;
  const auto units = this->units();
  std::string header = "time [s]";
  for (std::size_t c = 0; c < names_.size(); ++c) header += "," + names_[c] + " [" + units[c] + "]";
  write(header + "\n", true);  // a target that cannot be written fails at once
  for (std::size_t r = 0; r < rows_.size(); ++r) write_row(times_[r], rows_[r]);
}

std::vector<std::string> Recorder::units() const {
  const auto& u = assembly_.unknowns();
  std::vector<std::string> out;
  for (std::size_t c = 0, o = 0; c < index_.size(); ++c)
    out.push_back(index_[c] >= 0 ? u[index_[c]].unit : assembly_.observables()[observed_[o++]].observable->unit);
  for (const auto& d : derived_) out.push_back(d.unit);
  return out;
}

// Ten significant digits, as printf's %.10g writes them (std::to_chars with
// a precision is specified so) at a fraction of printf's cost.
void Recorder::write_row(double t, const std::vector<double>& row) {
  char buffer[40];
  auto append = [&](double v) {
    line_.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, 10).ptr);
  };
  line_.clear();
  append(t);
  for (double v : row) {
    line_ += ',';
    append(v);
  }
  line_ += '\n';
  write(line_);
}

void Recorder::close() {
  if (!csv_) return;
  errno = 0;
  std::FILE* f = csv_.release();
  if (std::fflush(f) != 0 || std::fclose(f) != 0)
    throw std::runtime_error("cannot write '" + csv_path_ + "': " + std::strerror(errno ? errno : EIO));
}

void Recorder::output(double t, const double* y, const double*) {
  times_.push_back(t);
  rows_.emplace_back(names_.size());
  fill(y, rows_.back().data());
  if (csv_) write_row(t, rows_.back());
}

void Recorder::event(double t, const std::string& description, const double* y) {
  Event e{t, description, std::vector<double>(names_.size())};
  fill(y, e.values.data());
  events_.push_back(std::move(e));
}

void Recorder::fill(const double* y, double* row) const {
  for (std::size_t c = 0, o = 0; c < index_.size(); ++c)
    row[c] = index_[c] >= 0 ? y[index_[c]] : assembly_.observable_value(observed_[o++], y);
  for (std::size_t c = 0; c < derived_.size(); ++c) row[index_.size() + c] = derived_[c].value(y);
}

bool Recorder::has(const std::string& name) const {
  return std::find(names_.begin(), names_.end(), name) != names_.end();
}

std::vector<double> Recorder::column(const std::string& name) const {
  for (std::size_t c = 0; c < names_.size(); ++c)
    if (names_[c] == name) {
      std::vector<double> out;
      for (const auto& row : rows_) out.push_back(row[c]);
      return out;
    }
  throw ModelError("'" + name + "' was not recorded");
}

}  // namespace fchps
