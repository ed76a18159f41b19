#include "store/read_only.hpp"

#include <cstdio>
#include <filesystem>
#include <string_view>

#include "core/error.hpp"

namespace fs = std::filesystem;

namespace volperf::store {
namespace {

// Bytes 18 and 19 of an SQLite header are 2 in WAL mode; false for anything that is not an SQLite file.
bool header_says_wal(const std::string& path) {
  unsigned char header[100] = {};
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return false;
  const std::size_t n = std::fread(header, 1, sizeof header, file);
  std::fclose(file);
  return n == sizeof header && std::string_view(reinterpret_cast<const char*>(header), 16) ==
                                   std::string_view("SQLite format 3\0", 16) &&
         (header[18] == 2 || header[19] == 2);
}

}  // namespace

std::string file_uri(const std::string& path) {
  std::string uri = "file:";
  for (unsigned char c : fs::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#' || c < 0x20) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      uri += buf;
    } else {
      uri += char(c);
    }
  }
  return uri;
}

std::string read_only_uri(const std::string& path) {
  std::error_code ec;
  const std::string wal = path + "-wal", shm = path + "-shm";
  const bool log_has_frames = fs::exists(wal, ec) && fs::file_size(wal, ec) > 0 && !ec;
  if (!header_says_wal(path)) return file_uri(path) + "?mode=ro";
  if (!log_has_frames) return file_uri(path) + "?immutable=1";
  if (!fs::exists(shm, ec))
    throw Error(ErrorKind::Database, path + ": has a write-ahead log (" + wal + ") but no -shm index, which a read-only "
                                            "open would have to create; open it once with write access (e.g. "
                                            "'volperf db init --db " + path + "') to fold the log in; left untouched");
  return file_uri(path) + "?mode=ro";
}

}  // namespace volperf::store
