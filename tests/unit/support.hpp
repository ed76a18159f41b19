#pragma once
// Test helpers: scratch directories and running the real volperf binary.
#include <filesystem>
#include <string>

namespace volperf::test {

// A fresh directory under the system temp dir, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the built volperf binary with the given arguments (a shell-quoted string) and optional env prefix.
CommandResult run_volperf(const std::string& args, const std::string& env = "");

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& content);

}  // namespace volperf::test
