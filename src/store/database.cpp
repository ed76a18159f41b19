#include "store/database.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "resources/resources.hpp"
#include "store/read_only.hpp"

namespace fs = std::filesystem;

namespace volperf::store {

namespace {

struct Migration {
  int version;
  std::string path;
};

std::vector<Migration> embedded_migrations() {
  std::vector<Migration> out;
  for (const std::string& path : resources::list("schema/")) {
    const std::string name = fs::path(path).filename().string();
    int version = 0;
    auto [ptr, ec] = std::from_chars(name.data(), name.data() + name.size(), version);
    if (ec != std::errc() || *ptr != '_' || version <= 0)
      throw Error(ErrorKind::Runtime, "embedded migration '" + path + "' is not named NNNN_description.sql");
    out.push_back({version, path});
  }
  std::sort(out.begin(), out.end(), [](auto& a, auto& b) { return a.version < b.version; });
  return out;
}

ErrorKind kind_of(int rc) {
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_FULL:
      return ErrorKind::Database;
    default:
      return ErrorKind::Runtime;
  }
}

[[noreturn]] void fail(sqlite3* db, int rc, std::string_view context) {
  const char* file = db ? sqlite3_db_filename(db, "main") : nullptr;
  std::string where = file && *file ? std::string(file) : std::string("database");
  std::string what = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  // The operating system's reason (permission denied, read-only file system, no space) where there is one.
  if (const int system = db ? sqlite3_system_errno(db) : 0; system && (rc & 0xff) != SQLITE_BUSY)
    what += " (" + std::string(std::strerror(system)) + ")";
  if ((rc & 0xff) == SQLITE_BUSY)
    what = "database is locked by another process (gave up after the busy timeout); try again when it finishes";
  std::string message = where + ": " + what;
  if (!context.empty()) message += " (while running: " + std::string(context.substr(0, 80)) + ")";
  throw Error(kind_of(rc), message);
}

}  // namespace

int latest_schema_version() {
  const auto migrations = embedded_migrations();
  return migrations.empty() ? 0 : migrations.back().version;
}

// ---- Statement ----

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db), stmt_(nullptr) {
  int rc = sqlite3_prepare_v2(db, sql.data(), int(sql.size()), &stmt_, nullptr);
  if (rc != SQLITE_OK) fail(db, rc, sql);
}
Statement::~Statement() { sqlite3_finalize(stmt_); }
Statement::Statement(Statement&& o) noexcept : db_(o.db_), stmt_(o.stmt_) { o.stmt_ = nullptr; }

static void check_bind(sqlite3* db, int rc) {
  if (rc != SQLITE_OK) fail(db, rc, "bind");
}
Statement& Statement::bind(int i, std::int64_t v) {
  check_bind(db_, sqlite3_bind_int64(stmt_, i, v));
  return *this;
}
Statement& Statement::bind(int i, double v) {
  check_bind(db_, sqlite3_bind_double(stmt_, i, v));
  return *this;
}
Statement& Statement::bind(int i, std::string_view v) {
  check_bind(db_, sqlite3_bind_text(stmt_, i, v.data(), int(v.size()), SQLITE_TRANSIENT));
  return *this;
}
Statement& Statement::bind(int i, Blob v) {
  // sqlite3_bind_blob64: a summary of a large volume may exceed what an int counts.
  check_bind(db_, sqlite3_bind_blob64(stmt_, i, v.bytes.data(), sqlite3_uint64(v.bytes.size()), SQLITE_TRANSIENT));
  return *this;
}
Statement& Statement::bind(int i, std::nullopt_t) {
  check_bind(db_, sqlite3_bind_null(stmt_, i));
  return *this;
}

bool Statement::step() {
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, rc, sqlite3_sql(stmt_));
}
void Statement::run() {
  while (step()) {
  }
}
void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::is_null(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
std::int64_t Statement::int64(int c) const { return sqlite3_column_int64(stmt_, c); }
double Statement::real(int c) const { return sqlite3_column_double(stmt_, c); }
std::string Statement::text(int c) const {
  const unsigned char* t = sqlite3_column_text(stmt_, c);
  return t ? std::string(reinterpret_cast<const char*>(t), sqlite3_column_bytes(stmt_, c)) : std::string();
}
std::string Statement::blob(int c) const {
  const void* b = sqlite3_column_blob(stmt_, c);
  return b ? std::string(static_cast<const char*>(b), std::size_t(sqlite3_column_bytes(stmt_, c))) : std::string();
}
std::optional<double> Statement::real_or_null(int c) const {
  return is_null(c) ? std::nullopt : std::optional<double>(real(c));
}
std::optional<std::int64_t> Statement::int64_or_null(int c) const {
  return is_null(c) ? std::nullopt : std::optional<std::int64_t>(int64(c));
}
std::optional<std::string> Statement::text_or_null(int c) const {
  return is_null(c) ? std::nullopt : std::optional<std::string>(text(c));
}
int Statement::column_count() const { return sqlite3_column_count(stmt_); }
std::string Statement::column_name(int c) const { return sqlite3_column_name(stmt_, c); }

// ---- Database ----

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}
Database::Database(Database&& o) noexcept : db_(o.db_), path_(std::move(o.path_)) { o.db_ = nullptr; }

void Database::exec(const std::string& sql) const {
  char* message = nullptr;
  int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    std::string what = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    if ((rc & 0xff) == SQLITE_BUSY) fail(db_, rc, sql);
    throw Error(kind_of(rc), path_ + ": " + what);
  }
}

std::int64_t Database::scalar_int(std::string_view sql) const {
  Statement s = prepare(sql);
  return s.step() ? s.int64(0) : 0;
}

int Database::schema_version() const { return int(scalar_int("PRAGMA user_version")); }

Database Database::open(const std::string& path, OpenOptions options) {
  if (path.empty()) fail_usage("--db needs a file path");
  const fs::path file(path);
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_directory(dir))
    throw Error(ErrorKind::Database, path + ": directory '" + dir.string() +
                                         "' does not exist (create it or pass another --db)");
  std::error_code ec;
  const bool existed = fs::exists(file, ec);
  if (existed && fs::is_directory(file))
    throw Error(ErrorKind::Database, path + ": is a directory, not a database file");
  if (!existed && (options.read_only || !options.create))
    throw Error(ErrorKind::Database, path + ": no such database (a collection or 'volperf db init' creates it)");

  // A write needs the file and its folder (the -wal and -shm live beside it): say so, with the cause, before
  // SQLite fails on the first read with "attempt to write a readonly database".
  if (!options.read_only) {
    const bool file_ok = !existed || ::access(path.c_str(), W_OK) == 0;
    const int file_errno = errno;
    if (!file_ok || ::access(dir.c_str(), W_OK) != 0)
      throw Error(ErrorKind::Database, path + ": cannot be opened for writing (" +
                                           (file_ok ? "folder '" + dir.string() + "': " : std::string()) +
                                           std::strerror(file_ok ? errno : file_errno) +
                                           "); commands that only read it (db info, export, plan, report) still work");
  }
  // URIs on every connection, so that merge's ATTACH of a read-only source URI is honoured too.
  int flags = (options.read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE) | SQLITE_OPEN_URI;
  if (!existed) flags |= SQLITE_OPEN_CREATE;
  const std::string uri = options.read_only ? read_only_uri(path) : file_uri(path);
  sqlite3* raw = nullptr;
  int rc = sqlite3_open_v2(uri.c_str(), &raw, flags, nullptr);
  Database db(raw, path);
  if (rc != SQLITE_OK) fail(raw, rc, "open");
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);
  sqlite3_extended_result_codes(raw, 1);

  // Identity first, with reads only: a refused file must stay byte-for-byte as it was.
  std::int64_t app_id = 0, version = 0, objects = 0;
  try {
    app_id = db.scalar_int("PRAGMA application_id");
    version = db.scalar_int("PRAGMA user_version");
    objects = db.scalar_int("SELECT count(*) FROM sqlite_schema");
  } catch (const Error&) {
    throw Error(ErrorKind::Database,
                path + ": cannot be read as a volperf database (" + sqlite3_errmsg(raw) + "); left untouched");
  }
  const bool fresh = app_id == 0 && version == 0 && objects == 0;
  if (!fresh && app_id != application_id) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08llx", static_cast<unsigned long long>(std::uint32_t(app_id)));
    throw Error(ErrorKind::Database, path + ": not a volperf database (application_id " + buf + ", " +
                                         std::to_string(objects) + " schema objects); left untouched");
  }
  const int latest = latest_schema_version();
  if (version > latest)
    throw Error(ErrorKind::Database, path + ": schema version " + std::to_string(version) +
                                         " is newer than this volperf supports (" + std::to_string(latest) +
                                         "); upgrade volperf to use it; left untouched");
  if (options.read_only) {
    if (fresh) throw Error(ErrorKind::Database, path + ": empty file, not a volperf database");
    if (version < latest)
      throw Error(ErrorKind::Database, path + ": schema version " + std::to_string(version) +
                                           " needs migrating to " + std::to_string(latest) +
                                           "; migrate it first with 'volperf db init --db " + path + "'");
    db.configure(options, false);
    return db;
  }
  db.configure(options, true);
  db.migrate();
  return db;
}

void Database::configure(const OpenOptions&, bool writable) {
  exec("PRAGMA foreign_keys = ON");
  if (writable) {
    // WAL lets readers work during a collection and survives kill -9 without corruption.
    Statement s = prepare("PRAGMA journal_mode = WAL");
    s.step();
    exec("PRAGMA synchronous = NORMAL");
  }
}

void Database::migrate() {
  for (const Migration& m : embedded_migrations()) {
    if (m.version <= schema_version()) continue;
    Transaction tx(*this);
    // Another process may have migrated between our check and the write lock.
    if (m.version <= schema_version()) continue;
    exec(std::string(resources::get(m.path)));
    exec("PRAGMA application_id = " + std::to_string(application_id));
    exec("PRAGMA user_version = " + std::to_string(m.version));
    tx.commit();
  }
}

// ---- Transaction ----

Transaction::Transaction(const Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }
Transaction::~Transaction() {
  if (!done_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}
void Transaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

// ---- checks ----

CheckResult check(const Database& db) {
  CheckResult result;
  {
    Statement s = db.prepare("PRAGMA integrity_check");
    while (s.step()) {
      std::string line = s.text(0);
      if (line != "ok") result.problems.push_back("integrity: " + line);
    }
  }
  {
    Statement s = db.prepare("PRAGMA foreign_key_check");
    while (s.step()) {
      result.problems.push_back("foreign key: table " + s.text(0) + " row " +
                                (s.is_null(1) ? std::string("?") : std::to_string(s.int64(1))) +
                                " references a missing row of " + s.text(2));
    }
  }
  if (db.scalar_int("PRAGMA application_id") != application_id)
    result.problems.push_back("application_id is not volperf's");
  if (db.schema_version() != latest_schema_version())
    result.problems.push_back("schema version " + std::to_string(db.schema_version()) + ", expected " +
                              std::to_string(latest_schema_version()));
  return result;
}

std::vector<std::pair<std::string, std::int64_t>> table_counts(const Database& db) {
  std::vector<std::string> names;
  Statement s = db.prepare(
      "SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite_%' ORDER BY name");
  while (s.step()) names.push_back(s.text(0));
  std::vector<std::pair<std::string, std::int64_t>> out;
  for (const auto& n : names) out.emplace_back(n, db.scalar_int("SELECT count(*) FROM \"" + n + "\""));
  return out;
}

}  // namespace volperf::store
