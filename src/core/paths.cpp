#include "core/paths.hpp"

#include <pwd.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace volperf::paths {

namespace fs = std::filesystem;

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::string shipped(const std::string& relative) {
  std::error_code ec;
  if (fs::exists(relative, ec)) return relative;
  const std::string dir = executable_dir();
  if (!dir.empty()) {
    const fs::path installed = fs::path(dir) / ".." / "share" / "volperf" / relative;
    if (fs::exists(installed, ec)) return installed.lexically_normal().string();
  }
  return relative;
}

std::string default_database() {
  std::error_code ec;
  if (fs::is_directory("db", ec)) return "db/volperf.sqlite";
  fs::path data;
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg == '/') {
    data = xdg;
  } else {
    const char* home = std::getenv("HOME");
    std::string h = home && *home ? home : "";
    if (h.empty())
      if (const passwd* pw = getpwuid(getuid()); pw && pw->pw_dir) h = pw->pw_dir;
    data = fs::path(h.empty() ? "." : h) / ".local" / "share";
  }
  const fs::path folder = data / "volperf";
  fs::create_directories(folder, ec);  // a failure shows when the database is opened, naming the path
  return (folder / "volperf.sqlite").string();
}

}  // namespace volperf::paths
