#pragma once
// Running the volperf binary through /bin/sh with redirections the test chooses (stdout to /dev/full, another
// user through setpriv), for the cases support.hpp's run_volperf cannot express.
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "support.hpp"

namespace volperf::test {

// `prefix` goes before the binary (e.g. "setpriv ... env"), `redirect` after the arguments (e.g. ">/dev/full");
// stdout is captured only when `redirect` does not redirect it.
inline CommandResult run_volperf_shell(const std::string& args, const std::string& redirect,
                                       const std::string& prefix = "") {
  TempDir tmp;
  const std::string out = tmp.file("stdout"), err = tmp.file("stderr");
  const std::string cmd = prefix + (prefix.empty() ? "" : " ") + "env NO_COLOR=1 " + VOLPERF_BINARY + " " + args + " >" +
                          out + " 2>" + err + " " + redirect + " </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

}  // namespace volperf::test
