#include "store/merge.hpp"

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "store/merge_copy.hpp"
#include "store/read_only.hpp"

namespace volperf::store {

namespace {

using merge_detail::for_alias;
using merge_detail::merge_one;

// SQLite attaches at most 10 databases by default; one name is reserved for "main"'s temp use.
constexpr std::size_t max_sources = 9;

void validate_source(const std::string& path, const Database& target) {
  std::error_code ec;
  if (std::filesystem::equivalent(path, target.path(), ec))
    throw Error(ErrorKind::Usage, path + ": is the target database itself");
  Database source = Database::open(path, {.create = false, .read_only = true});
  const CheckResult result = check(source);
  if (!result.problems.empty())
    throw Error(ErrorKind::Database, path + ": refused, it fails the database check (" + result.problems.front() +
                                         "); the target was not changed");
}

// The first key of `sql` (a query returning one text column) or empty.
std::string first_conflict(const Database& db, const std::string& sql) {
  Statement s = db.prepare(sql);
  return s.step() ? s.text(0) : std::string();
}

void refuse_conflicts(const Database& db, const std::string& alias, const std::string& source_path) {
  struct Rule {
    const char* what;
    std::string sql;
  };
  const std::vector<Rule> rules = {
      {"device", R"(SELECT s.fingerprint || ' (' || s.name || ')' FROM src.device s JOIN main.device m USING (fingerprint)
                    WHERE s.vendor IS NOT m.vendor OR s.name IS NOT m.name OR s.device_type IS NOT m.device_type
                       OR s.origin IS NOT m.origin LIMIT 1)"},
      {"volume", R"(SELECT s.content_hash || ' (' || s.name || ')' FROM src.volume s JOIN main.volume m USING (content_hash)
                    WHERE s.dim_x IS NOT m.dim_x OR s.dim_y IS NOT m.dim_y OR s.dim_z IS NOT m.dim_z
                       OR s.value_type IS NOT m.value_type OR s.file_bytes IS NOT m.file_bytes LIMIT 1)"},
      {"configuration", R"(SELECT s.config_hash FROM src.configuration s JOIN main.configuration m USING (config_hash)
                           WHERE json(s.params) IS NOT json(m.params) LIMIT 1)"},
      {"external source", R"(SELECT s.name FROM src.external_source s JOIN main.external_source m USING (name)
                             WHERE s.files IS NOT m.files OR s.description IS NOT m.description LIMIT 1)"},
      {"run", R"(SELECT s.uuid FROM src.run s JOIN main.run m USING (uuid)
                 LEFT JOIN src.device sd ON sd.device_id = s.device_id
                 LEFT JOIN main.device md ON md.device_id = m.device_id
                 WHERE s.kind IS NOT m.kind OR s.host IS NOT m.host OR s.started_at IS NOT m.started_at
                    OR s.status IS NOT m.status OR s.finished_at IS NOT m.finished_at
                    OR sd.fingerprint IS NOT md.fingerprint
                    OR (SELECT count(*) FROM src.config_result WHERE run_id = s.run_id)
                       IS NOT (SELECT count(*) FROM main.config_result WHERE run_id = m.run_id)
                    OR (SELECT count(*) FROM src.device_measurement WHERE run_id = s.run_id)
                       IS NOT (SELECT count(*) FROM main.device_measurement WHERE run_id = m.run_id)
                    OR (SELECT count(*) FROM src.anchor_result WHERE run_id = s.run_id)
                       IS NOT (SELECT count(*) FROM main.anchor_result WHERE run_id = m.run_id)
                    OR (SELECT count(*) FROM src.split_result JOIN src.config_result USING (result_id) WHERE run_id = s.run_id)
                       IS NOT (SELECT count(*) FROM main.split_result JOIN main.config_result USING (result_id)
                               WHERE run_id = m.run_id)
                    OR (SELECT count(*) FROM src.frame WHERE run_id = s.run_id)
                       IS NOT (SELECT count(*) FROM main.frame WHERE run_id = m.run_id)
                    OR (SELECT count(*) FROM src.frame_model WHERE run_id = s.run_id)
                       IS NOT (SELECT count(*) FROM main.frame_model WHERE run_id = m.run_id)
                 LIMIT 1)"},
      // A run already in the target is skipped whole; its frames and models must be the ones it has.
      {"frame", R"(SELECT r.uuid || ' ' || s.role || ' frame ' || s.seq FROM src.frame s JOIN src.run r USING (run_id)
                   JOIN main.run mr ON mr.uuid = r.uuid
                   JOIN main.frame m ON m.run_id = mr.run_id AND m.role = s.role AND m.seq = s.seq
                   WHERE s.sequence IS NOT m.sequence OR s.seed IS NOT m.seed OR s.n IS NOT m.n
                      OR s.median_ms IS NOT m.median_ms OR s.samples IS NOT m.samples
                      OR s.predicted_ms IS NOT m.predicted_ms LIMIT 1)"},
      {"frame model", R"(SELECT r.uuid || ' ' || s.name FROM src.frame_model s JOIN src.run r USING (run_id)
                         JOIN main.run mr ON mr.uuid = r.uuid
                         JOIN main.frame_model m ON m.run_id = mr.run_id AND m.name = s.name
                         WHERE s.form IS NOT m.form OR s.intercept IS NOT m.intercept OR s.terms IS NOT m.terms
                            OR s.floor_ms IS NOT m.floor_ms LIMIT 1)"},
  };
  for (const Rule& rule : rules) {
    const std::string key = first_conflict(db, for_alias(rule.sql, alias));
    if (!key.empty())
      throw Error(ErrorKind::Input, source_path + ": conflicting duplicate " + rule.what + " " + key +
                                        ": same key as in the target but different content; nothing was merged");
  }
}

}  // namespace

const std::map<std::string, std::string>& tables_not_merged() {
  static const std::map<std::string, std::string> tables = {
      {"plan_cache", "derived data: keyed by a fingerprint of this build and every training row, so the merged "
                     "database misses and recomputes; rows may be deleted at any time (schema 6)"},
      {"file_pass", "derived data: a volume file's identity on this machine and what a pass over it found; "
                    "rows may be deleted at any time (schema 15)"},
      {"brick_summary", "derived data: a volume's brick summary for the work estimate, recomputed from the file "
                        "when missing (schema 15)"},
      {"work_estimate", "derived data: keyed by the frames and this build, recomputed when missing (schema 15)"},
  };
  return tables;
}

std::vector<MergeCounts> merge_databases(const Database& target, const std::vector<std::string>& sources) {
  if (sources.empty()) fail_usage("merge needs at least one database to merge from");
  if (sources.size() > max_sources)
    fail_usage("merge takes at most " + std::to_string(max_sources) + " databases at a time; merge in batches");
  for (const auto& path : sources) validate_source(path, target);

  // ATTACH is not allowed inside a transaction: attach every source read-only first, then merge all of
  // them in one write transaction so that an error anywhere leaves the target as it was.
  std::vector<std::string> aliases;
  struct Detach {
    const Database& db;
    std::vector<std::string>& aliases;
    ~Detach() {
      for (const auto& a : aliases) sqlite3_exec(db.handle(), ("DETACH " + a).c_str(), nullptr, nullptr, nullptr);
    }
  } detach{target, aliases};
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const std::string alias = "src" + std::to_string(i);
    target.prepare("ATTACH DATABASE ? AS " + alias).bind(1, read_only_uri(sources[i])).run();
    aliases.push_back(alias);
  }

  std::vector<MergeCounts> counts;
  Transaction tx(target);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    refuse_conflicts(target, aliases[i], sources[i]);
    counts.push_back(merge_one(target, aliases[i]));
  }
  tx.commit();
  return counts;
}

}  // namespace volperf::store
