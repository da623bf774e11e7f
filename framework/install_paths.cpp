#include "fchps/framework/install_paths.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <system_error>

namespace fs = std::filesystem;

namespace fchps {

const std::string& installed_data_dir() {
  static const std::string dir = [] {
    Dl_info info{};
    // The file this function was loaded from: the shared library (or a program linked statically).
    if (dladdr(reinterpret_cast<void*>(&installed_data_dir), &info) == 0 || !info.dli_fname) return std::string();
    std::error_code ec;
    const fs::path self = fs::canonical(info.dli_fname, ec);
    if (ec) return std::string();
    const fs::path data = (self.parent_path() / FCHPS_LIB_TO_DATA).lexically_normal();
    // The installed tree has its scenario folder; a build tree has none there.
    if (!fs::is_directory(data / "scenarios", ec)) return std::string();
    return data.string();
  }();
  return dir;
}

std::string bundled_path(const std::string& installed, const std::string& in_source) {
  const std::string& data = installed_data_dir();
  if (!data.empty()) return (fs::path(data) / installed).string();
  return (fs::path(FCHPS_SOURCE_DIR) / in_source).string();
}

}  // namespace fchps
