// `volperf --help` lists the subcommands in one fixed order (cli::help_order()), whatever order the linker
// ran their registrars in.
#include <catch2/catch.hpp>

#include <algorithm>
#include <sstream>

#include "cli/command.hpp"
#include "support.hpp"

TEST_CASE("volperf --help lists the subcommands in the workflow order", "[cli]") {
  const auto r = volperf::test::run_volperf("--help");
  REQUIRE(r.exit_code == 0);
  const auto at = r.out.find("Subcommands:\n");
  REQUIRE(at != std::string::npos);
  std::istringstream lines(r.out.substr(at + 13));
  std::vector<std::string> listed;
  for (std::string line; std::getline(lines, line) && !line.empty();) {
    std::istringstream words(line);
    std::string name;
    words >> name;
    listed.push_back(name);
  }
  const std::vector<std::string> workflow = {"devices", "bench",   "volumes", "render", "collect", "merge", "import",
                                             "report",  "plan",    "catalog", "frame",  "fit",     "export", "db"};
  CHECK(listed == workflow);
  // The same order as the list the binary sorts by; only the hidden loo-speed is not shown.
  std::vector<std::string> shown = volperf::cli::help_order();
  shown.erase(std::remove(shown.begin(), shown.end(), "loo-speed"), shown.end());
  CHECK(shown == workflow);
  CHECK(volperf::test::run_volperf("--help").out == r.out);
}
