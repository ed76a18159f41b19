#pragma once
// Shared by the libFuzzer harnesses (tests/fuzz/README.md). A harness feeds bytes to one parser the way the
// product does and lets only the exceptions that parser documents pass: any other exception, a crash, a
// sanitizer report, a hang or an allocation past libFuzzer's -rss_limit_mb is a finding.
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <string_view>
#include <unistd.h>

namespace volperf::fuzz {

// One scratch folder per process (the parsers read files by name), in TMPDIR, removed at exit.
inline const std::string& scratch() {
  static const std::string dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/volperf-fuzz-XXXXXX";
    if (!mkdtemp(pattern.data())) std::abort();
    static std::string removed = pattern;
    std::atexit([] { std::system(("rm -rf '" + removed + "'").c_str()); });
    return pattern;
  }();
  return dir;
}

inline std::string write_file(const std::string& name, std::string_view bytes) {
  const std::string path = scratch() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
  return path;
}

// The input cut at its first NUL into two files' contents (header and data, devices and timings).
inline std::pair<std::string_view, std::string_view> split_at_nul(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const auto cut = all.find('\0');
  if (cut == std::string_view::npos) return {all, {}};
  return {all.substr(0, cut), all.substr(cut + 1)};
}

}  // namespace volperf::fuzz
