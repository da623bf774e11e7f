#include "fchps/app/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace fs = std::filesystem;

namespace fchps {

namespace {

std::string reason(int error) { return std::strerror(error ? error : EIO); }

std::string host_name() {
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  return host;
}

// A target that exists must be a regular file: rename() would replace a device node or a link's target.
void check_regular(const std::string& path) {
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw OutputError("cannot write '" + path + "': it exists and is not a regular file (a device, a link or a folder)");
}

void write_all(const std::string& path, const std::string& text) {
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw OutputError("cannot write '" + path + "': " + reason(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  const int error = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) throw OutputError("cannot write '" + path + "': " + reason(written ? errno : error));
}

}  // namespace

void write_file(const std::string& path, const std::string& text) {
  check_regular(path);
  write_all(path, text);
}

void write_file_atomically(const std::string& path, const std::string& text) {
  check_regular(path);
  const std::string tmp = path + ".tmp." + host_name() + "." + std::to_string(getpid());
  try {
    write_all(tmp, text);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::error_code ec;
    fs::remove(tmp, ec);
    throw OutputError("cannot rename '" + tmp + "' to '" + path + "': " + reason(error));
  }
}

FolderLock::FolderLock(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError("cannot create the folder '" + dir + "': " + ec.message());
  const std::string path = (fs::path(dir) / ".fchps.lock").string();
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError("cannot lock the folder '" + dir + "': " + reason(errno));
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK)
      throw FolderBusy("another fchps run is writing into '" + dir + "'; wait for it or choose another --out");
    throw OutputError("cannot lock the folder '" + dir + "': " + reason(error));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) close(fd_);  // releases the lock
}

}  // namespace fchps
