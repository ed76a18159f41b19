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
// The same through /bin/sh with redirections the test chooses: `prefix` goes before the binary (environment
// assignments, or e.g. "setpriv ... env" for another user), `redirect` after the arguments (e.g. ">/dev/full");
// stdout is captured only when `redirect` does not redirect it.
// `binary` replaces the built binary (e.g. a copy another user may execute).
CommandResult run_volperf_shell(const std::string& args, const std::string& redirect, const std::string& prefix = "",
                                const std::string& binary = VOLPERF_BINARY);

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& content);

}  // namespace volperf::test
