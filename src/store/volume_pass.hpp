#pragma once
// The pass cache (schema 15): what one pass over a volume file found, so a later `volperf plan --volume` on
// the same, unchanged file answers without reading it (plan/volume_file.hpp decides when to use it). Derived
// data: merge and export ignore these tables, and any row may be deleted at any time.
#include <optional>
#include <string>

#include "store/database.hpp"

namespace volperf::store {

struct FilePassRow {
  std::string identity;      // the files' device, inode, size and times, as the caller states them
  std::string content_hash;
  std::string stats_json;    // value range and statistics
  double pass_seconds = 0;
  std::int64_t bytes = 0;    // voxel bytes the pass read
};

// The row of a header file (absolute path), or none. Throws Error(Database) where the table is missing (a
// database older than schema 15 opened read-only).
std::optional<FilePassRow> find_file_pass(const Database& db, const std::string& path);
void put_file_pass(const Database& db, const std::string& path, const FilePassRow& row);

// The writers below replace what they find and open no transaction: the caller's holds them together.

// The compressed brick summary of a content hash on bricks of `brick_size` in the caller's `format`.
std::optional<std::string> find_brick_summary(const Database& db, const std::string& content_hash, int brick_size,
                                              int format);
void put_brick_summary(const Database& db, const std::string& content_hash, int brick_size, int format,
                       const std::string& bytes);

// A work estimate (JSON) of a content hash under the caller's key (its frames, estimator and build).
std::optional<std::string> find_work_estimate(const Database& db, const std::string& content_hash,
                                              const std::string& key);
void put_work_estimate(const Database& db, const std::string& content_hash, const std::string& key,
                       const std::string& estimate_json);

}  // namespace volperf::store
