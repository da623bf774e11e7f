// Output files that never lose results silently: every write is checked and
// a failure names the path and the operating system's reason; a result file
// appears whole or not at all (written aside, then renamed); only regular
// files are replaced; an output folder is locked by the run writing into it.
#pragma once

#include <stdexcept>
#include <string>

namespace fchps {

// A write that failed (a full disk, no permission): exit status 1.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes `text` to `path` through a temporary beside it (named after this
// host and process) and a rename. Refuses a target that exists and is not a
// regular file (a device, a directory). Throws OutputError.
void write_file_atomically(const std::string& path, const std::string& text);

// Writes a file in one go, checking every byte (for files a reader takes as a
// whole anyway: tables, plots' data). Refuses non-regular targets. Throws OutputError.
void write_file(const std::string& path, const std::string& text);

// An output folder, created if needed and locked for this process until the
// lock is destroyed (or the process ends, even by kill -9): a second run into
// the same folder is refused instead of interleaving its rows with the first.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir);  // throws OutputError, or UsageError-like std::runtime_error when taken
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Thrown when another process holds the folder: bad usage, exit status 2.
struct FolderBusy : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace fchps
