#include "store/volume_pass.hpp"

#include "core/util.hpp"

namespace volperf::store {

std::optional<FilePassRow> find_file_pass(const Database& db, const std::string& path) {
  Statement s = db.prepare("SELECT identity, content_hash, stats, pass_seconds, bytes FROM file_pass WHERE path = ?");
  s.bind_all(path);
  if (!s.step()) return std::nullopt;
  return FilePassRow{s.text(0), s.text(1), s.text(2), s.real(3), s.int64(4)};
}

void put_file_pass(const Database& db, const std::string& path, const FilePassRow& r) {
  db.prepare("INSERT OR REPLACE INTO file_pass (path, identity, content_hash, stats, pass_seconds, bytes, created_at) "
             "VALUES (?, ?, ?, ?, ?, ?, ?)")
      .bind_all(path, r.identity, r.content_hash, r.stats_json, r.pass_seconds, r.bytes, util::utc_now_iso8601())
      .run();
}

std::optional<std::string> find_brick_summary(const Database& db, const std::string& content_hash, int brick_size,
                                              int format) {
  Statement s = db.prepare("SELECT summary FROM brick_summary WHERE content_hash = ? AND brick_size = ? AND format = ?");
  s.bind_all(content_hash, brick_size, format);
  if (!s.step()) return std::nullopt;
  return s.blob(0);
}

void put_brick_summary(const Database& db, const std::string& content_hash, int brick_size, int format,
                       const std::string& bytes) {
  // One format per volume and brick size: an entry of an older format is dead weight.
  db.prepare("DELETE FROM brick_summary WHERE content_hash = ? AND brick_size = ?").bind_all(content_hash, brick_size).run();
  db.prepare("INSERT INTO brick_summary (content_hash, brick_size, format, summary, created_at) VALUES (?, ?, ?, ?, ?)")
      .bind_all(content_hash, brick_size, format, Blob{bytes}, util::utc_now_iso8601())
      .run();
}

std::optional<std::string> find_work_estimate(const Database& db, const std::string& content_hash,
                                              const std::string& key) {
  Statement s = db.prepare("SELECT estimate FROM work_estimate WHERE content_hash = ? AND key = ?");
  s.bind_all(content_hash, key);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

void put_work_estimate(const Database& db, const std::string& content_hash, const std::string& key,
                       const std::string& estimate_json) {
  db.prepare("INSERT OR REPLACE INTO work_estimate (content_hash, key, estimate, created_at) VALUES (?, ?, ?, ?)")
      .bind_all(content_hash, key, estimate_json, util::utc_now_iso8601())
      .run();
}

}  // namespace volperf::store
