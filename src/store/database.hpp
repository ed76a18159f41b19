#pragma once
// The performance database: one SQLite file, WAL mode, foreign keys on, STRICT tables, migrations from
// schema/*.sql applied in order inside transactions. A file that is not ours, or is newer than this
// build, is refused before anything is written to it.
#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace volperf::store {

inline constexpr std::int32_t application_id = 0x566f6c50;  // "VolP"

// The schema version this build writes: the highest migration number embedded in it.
int latest_schema_version();

// Bytes bound as a BLOB (a std::string_view binds as TEXT).
struct Blob {
  std::string_view bytes;
};

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, std::int64_t(value)); }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, std::nullopt_t);
  Statement& bind(int index, Blob value);
  template <class T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind(index, std::nullopt);
  }
  // Binds all arguments to parameters 1..N.
  template <class... Args>
  Statement& bind_all(const Args&... args) {
    int i = 0;
    (bind(++i, args), ...);
    return *this;
  }

  bool step();  // true while a row is available
  void run();   // step to completion, for statements without results
  void reset();

  bool is_null(int column) const;
  std::int64_t int64(int column) const;
  double real(int column) const;
  std::string text(int column) const;
  std::string blob(int column) const;  // a BLOB's bytes (also a TEXT's)
  std::optional<double> real_or_null(int column) const;
  std::optional<std::int64_t> int64_or_null(int column) const;
  std::optional<std::string> text_or_null(int column) const;
  int column_count() const;
  std::string column_name(int column) const;
  sqlite3_stmt* handle() const { return stmt_; }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_;
};

struct OpenOptions {
  bool create = true;           // create and migrate a missing file
  bool read_only = false;       // never write, never migrate (export, report, db info on others' files)
  int busy_timeout_ms = 5000;
};

class Database {
 public:
  static Database open(const std::string& path, OpenOptions options = {});
  ~Database();
  Database(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  sqlite3* handle() const { return db_; }
  const std::string& path() const { return path_; }
  int schema_version() const;

  Statement prepare(std::string_view sql) const { return Statement(db_, sql); }
  void exec(const std::string& sql) const;
  std::int64_t last_insert_id() const { return sqlite3_last_insert_rowid(db_); }
  int changes() const { return sqlite3_changes(db_); }
  std::int64_t scalar_int(std::string_view sql) const;

 private:
  Database(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  void configure(const OpenOptions& options, bool writable);
  void migrate();
  sqlite3* db_;
  std::string path_;
};

// BEGIN IMMEDIATE on construction, ROLLBACK on destruction unless commit() was called.
class Transaction {
 public:
  explicit Transaction(const Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  const Database& db_;
  bool done_ = false;
};

struct CheckResult {
  std::vector<std::string> problems;  // empty when the database is sound
};
// PRAGMA integrity_check and foreign_key_check plus identity checks; read-only.
CheckResult check(const Database& db);

// Row counts of every user table, in name order.
std::vector<std::pair<std::string, std::int64_t>> table_counts(const Database& db);

}  // namespace volperf::store
