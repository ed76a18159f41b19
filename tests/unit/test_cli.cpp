#include <catch2/catch.hpp>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "store/database.hpp"
#include "support.hpp"

using volperf::test::run_volperf;
using volperf::test::TempDir;

TEST_CASE("an unknown subcommand is a usage error", "[cli]") {
  const auto r = run_volperf("frobnicate");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error: unknown subcommand 'frobnicate'"));
  CHECK(r.out.empty());
}

TEST_CASE("no subcommand and an unknown option are usage errors", "[cli]") {
  CHECK(run_volperf("").exit_code == 2);
  const auto r = run_volperf("devices --no-such-option");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error:"));
}

TEST_CASE("the global help lists subcommands and exit codes", "[cli]") {
  const auto r = run_volperf("--help");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("devices") && Catch::Contains("db") && Catch::Contains("Exit codes"));
}

TEST_CASE("the version line names the revision the binary was built from, not an older configure", "[cli]") {
  const auto r = run_volperf("--version");
  REQUIRE(r.exit_code == 0);
  // The revision as git sees the source tree now (CTest runs right after the build that recorded it).
  std::string revision;
  if (FILE* git = popen("git -C '" VOLPERF_SOURCE_DIR "' describe --always --dirty --abbrev=12 2>/dev/null", "r")) {
    char line[128] = {};
    if (fgets(line, sizeof line, git)) revision = line;
    pclose(git);
  }
  while (!revision.empty() && (revision.back() == '\n' || revision.back() == '\r')) revision.pop_back();
  CHECK_THAT(r.out, Catch::Contains("(" + (revision.empty() ? std::string("unknown") : revision) + ")"));
}

TEST_CASE("a --db in a missing directory is refused with exit 5", "[cli]") {
  TempDir dir;
  const std::string db = dir.file("missing/dir/volperf.sqlite");
  const auto r = run_volperf("db init --db " + db);
  CHECK(r.exit_code == 5);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error: " + db) && Catch::Contains("does not exist"));
  CHECK_FALSE(std::filesystem::exists(dir.file("missing")));
}

TEST_CASE("db init, info and check through the command line", "[cli]") {
  TempDir dir;
  const std::string db = dir.file("v.sqlite");
  REQUIRE(run_volperf("db init --db " + db).exit_code == 0);
  const auto info = run_volperf("db info --json", "VOLPERF_DB=" + db);
  REQUIRE(info.exit_code == 0);
  const auto j = nlohmann::json::parse(info.out);
  CHECK(j["schema_version"] == 1);
  CHECK(j["db_schema_version"] == volperf::store::latest_schema_version());
  CHECK(j["path"] == db);
  CHECK(j["tables"]["device"] == 0);
  const auto check = run_volperf("db check --db " + db);
  CHECK(check.exit_code == 0);
  CHECK_THAT(check.out, Catch::Contains("ok"));
}

TEST_CASE("db check exits 5 and names the problem", "[cli]") {
  TempDir dir;
  const std::string db = dir.file("v.sqlite");
  REQUIRE(run_volperf("db init --db " + db).exit_code == 0);
  {
    auto handle = volperf::store::Database::open(db);
    handle.exec("PRAGMA foreign_keys = OFF");
    handle.exec("INSERT INTO external_timing (source_id, device_id, workload, time_ms) VALUES (1, 1, 'w', 2.0)");
  }
  const auto r = run_volperf("db check --db " + db);
  CHECK(r.exit_code == 5);
  CHECK_THAT(r.err, Catch::Contains("external_timing"));
}

TEST_CASE("db info on a newer-schema database exits 5 and leaves it", "[cli]") {
  TempDir dir;
  const std::string db = dir.file("v.sqlite");
  {
    auto handle = volperf::store::Database::open(db);
    handle.exec("PRAGMA user_version = 999");
  }
  const std::string before = volperf::test::read_file(db);
  const auto r = run_volperf("db info --db " + db);
  CHECK(r.exit_code == 5);
  CHECK_THAT(r.err, Catch::Contains("newer"));
  CHECK(volperf::test::read_file(db) == before);
}
