#include <sqlite3.h>

#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "store/database.hpp"
#include "support.hpp"

using namespace volperf;
using volperf::test::read_file;
using volperf::test::TempDir;

namespace {
// Plain SQLite access, bypassing volperf's checks, to build the files the checks must refuse.
void raw_exec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open(path.c_str(), &db) == SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  INFO((message ? message : ""));
  sqlite3_free(message);
  sqlite3_close(db);
  REQUIRE(rc == SQLITE_OK);
}

ErrorKind open_error_kind(const std::string& path, std::string& message, store::OpenOptions options = {}) {
  try {
    store::Database::open(path, options);
  } catch (const Error& e) {
    message = e.what();
    return e.kind();
  }
  FAIL("open succeeded but should have been refused");
  return ErrorKind::Runtime;
}
}  // namespace

TEST_CASE("a new database is created at the latest schema", "[store]") {
  TempDir dir;
  auto db = store::Database::open(dir.file("new.sqlite"));
  CHECK(db.schema_version() == store::latest_schema_version());
  CHECK(db.schema_version() >= 1);
  CHECK(db.scalar_int("PRAGMA application_id") == store::application_id);
  CHECK(db.scalar_int("PRAGMA foreign_keys") == 1);
  auto mode = db.prepare("PRAGMA journal_mode");
  REQUIRE(mode.step());
  CHECK(mode.text(0) == "wal");
  for (const char* table : {"device", "run", "device_measurement", "volume", "configuration", "config_result",
                            "sample", "external_source", "external_timing"}) {
    INFO(table);
    CHECK(db.scalar_int(std::string("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = '") + table +
                        "'") == 1);
    // STRICT: a text in an INTEGER column is rejected rather than stored.
  }
  CHECK_THROWS(db.exec("INSERT INTO sample (result_id, idx, ms) VALUES (1, 'x', 1.0)"));
  CHECK(store::check(db).problems.empty());
}

TEST_CASE("re-opening a current database changes nothing", "[store]") {
  TempDir dir;
  const std::string path = dir.file("v.sqlite");
  std::int64_t cookie = 0;
  {
    auto db = store::Database::open(path);
    cookie = db.scalar_int("PRAGMA schema_version");
  }
  const std::string before = read_file(path);
  {
    auto db = store::Database::open(path);
    CHECK(db.scalar_int("PRAGMA schema_version") == cookie);
    CHECK(db.schema_version() == store::latest_schema_version());
  }
  CHECK(read_file(path) == before);
}

TEST_CASE("a newer schema is refused and the file is left byte for byte", "[store]") {
  TempDir dir;
  const std::string path = dir.file("newer.sqlite");
  { store::Database::open(path); }
  raw_exec(path, "PRAGMA user_version = " + std::to_string(store::latest_schema_version() + 1));
  const std::string before = read_file(path);
  std::string message;
  CHECK(open_error_kind(path, message) == ErrorKind::Database);
  CHECK_THAT(message, Catch::Contains(path) && Catch::Contains("newer than this volperf supports"));
  CHECK(read_file(path) == before);
}

TEST_CASE("a foreign SQLite file is refused and left untouched", "[store]") {
  TempDir dir;
  const std::string path = dir.file("other.sqlite");
  raw_exec(path, "CREATE TABLE notes (id INTEGER PRIMARY KEY, body TEXT); INSERT INTO notes VALUES (1, 'x');");
  const std::string before = read_file(path);
  std::string message;
  CHECK(open_error_kind(path, message) == ErrorKind::Database);
  CHECK_THAT(message, Catch::Contains("not a volperf database"));
  CHECK(read_file(path) == before);
}

TEST_CASE("a file that is not SQLite at all is refused and left untouched", "[store]") {
  TempDir dir;
  const std::string path = dir.file("text.sqlite");
  volperf::test::write_file(path, "this is a CSV file, not a database\n1,2,3\n");
  const std::string before = read_file(path);
  std::string message;
  CHECK(open_error_kind(path, message) == ErrorKind::Database);
  CHECK_THAT(message, Catch::Contains(path));
  CHECK(read_file(path) == before);
}

TEST_CASE("a missing directory and a missing read-only file are clear errors", "[store]") {
  TempDir dir;
  std::string message;
  CHECK(open_error_kind(dir.file("no/such/dir/x.sqlite"), message) == ErrorKind::Database);
  CHECK_THAT(message, Catch::Contains("does not exist"));
  CHECK(open_error_kind(dir.file("absent.sqlite"), message, {.create = false}) == ErrorKind::Database);
  CHECK_THAT(message, Catch::Contains("no such database"));
  CHECK_FALSE(std::filesystem::exists(dir.file("absent.sqlite")));
}

TEST_CASE("a locked database gives up with a clear error", "[store]") {
  TempDir dir;
  const std::string path = dir.file("locked.sqlite");
  auto holder = store::Database::open(path);
  holder.exec("BEGIN EXCLUSIVE");
  auto other = store::Database::open(path, {.busy_timeout_ms = 50});
  try {
    other.exec("INSERT INTO external_source (name, imported_at) VALUES ('x', 'now')");
    FAIL("write through a held lock succeeded");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::Database);
    CHECK_THAT(std::string(e.what()), Catch::Contains("locked"));
  }
  holder.exec("ROLLBACK");
}

TEST_CASE("a transaction that is not committed leaves nothing", "[store]") {
  TempDir dir;
  auto db = store::Database::open(dir.file("tx.sqlite"));
  try {
    store::Transaction tx(db);
    db.exec("INSERT INTO external_source (name, imported_at) VALUES ('half', 'now')");
    throw std::runtime_error("interrupted");
  } catch (const std::runtime_error&) {
  }
  CHECK(db.scalar_int("SELECT count(*) FROM external_source") == 0);
}

TEST_CASE("check finds a broken foreign key", "[store]") {
  TempDir dir;
  const std::string path = dir.file("broken.sqlite");
  { store::Database::open(path); }
  raw_exec(path,
           "PRAGMA foreign_keys = OFF;"
           "INSERT INTO external_timing (source_id, device_id, workload, time_ms) VALUES (42, 7, 'w', 1.0);");
  auto db = store::Database::open(path);
  const auto result = store::check(db);
  REQUIRE_FALSE(result.problems.empty());
  CHECK_THAT(result.problems.front(), Catch::Contains("external_timing"));
}
