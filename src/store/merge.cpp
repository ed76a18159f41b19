#include "store/merge.hpp"

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"

namespace volperf::store {

namespace {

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

// The merge statements are written against schema "src."; each source is attached under its own alias.
std::string for_alias(std::string sql, const std::string& alias) {
  for (std::size_t at = sql.find("src."); at != std::string::npos; at = sql.find("src.", at + alias.size()))
    sql.replace(at, 3, alias);
  return sql;
}

// file: URI with mode=ro, so the source is never written, not even by a WAL checkpoint.
std::string read_only_uri(const std::string& path) {
  std::string uri = "file:";
  for (unsigned char c : std::filesystem::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#' || c < 0x20) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      uri += buf;
    } else {
      uri += char(c);
    }
  }
  return uri + "?mode=ro";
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
                 LIMIT 1)"},
  };
  for (const Rule& rule : rules) {
    const std::string key = first_conflict(db, for_alias(rule.sql, alias));
    if (!key.empty())
      throw Error(ErrorKind::Input, source_path + ": conflicting duplicate " + rule.what + " " + key +
                                        ": same key as in the target but different content; nothing was merged");
  }
}

MergeCounts merge_one(const Database& db, const std::string& alias) {
  auto insert = [&](const std::string& sql) -> std::int64_t {
    db.exec(for_alias(sql, alias));
    return db.changes();
  };
  MergeCounts c;
  c.added["device"] = insert(R"(
    INSERT INTO main.device (fingerprint, fingerprint_rule, origin, vendor, name, device_type, architecture,
      compute_units, stream_processors, stream_processor_rule, max_clock_mhz, global_mem_bytes, local_mem_bytes,
      max_alloc_bytes, image_support, vendor_bandwidth_gbs, vendor_fp32_gflops, vram_gb, price_usd, first_seen)
    SELECT fingerprint, fingerprint_rule, origin, vendor, name, device_type, architecture, compute_units,
      stream_processors, stream_processor_rule, max_clock_mhz, global_mem_bytes, local_mem_bytes, max_alloc_bytes,
      image_support, vendor_bandwidth_gbs, vendor_fp32_gflops, vram_gb, price_usd, first_seen
    FROM src.device WHERE fingerprint NOT IN (SELECT fingerprint FROM main.device))");
  c.added["volume"] = insert(R"(
    INSERT INTO main.volume (content_hash, name, path, format, dim_x, dim_y, dim_z, bits, value_type, file_bytes,
      spacing_x, spacing_y, spacing_z, value_min, value_max, noise_threshold, fill_fraction, brick_size,
      brick_occupancy, histogram, generator, added_at)
    SELECT content_hash, name, path, format, dim_x, dim_y, dim_z, bits, value_type, file_bytes, spacing_x,
      spacing_y, spacing_z, value_min, value_max, noise_threshold, fill_fraction, brick_size, brick_occupancy,
      histogram, generator, added_at
    FROM src.volume WHERE content_hash NOT IN (SELECT content_hash FROM main.volume))");
  c.added["configuration"] = insert(R"(
    INSERT INTO main.configuration (config_hash, params)
    SELECT config_hash, params FROM src.configuration
    WHERE config_hash NOT IN (SELECT config_hash FROM main.configuration))");
  c.added["external_source"] = insert(R"(
    INSERT INTO main.external_source (name, description, files, imported_at)
    SELECT name, description, files, imported_at FROM src.external_source
    WHERE name NOT IN (SELECT name FROM main.external_source))");
  c.added["external_timing"] = insert(R"(
    INSERT INTO main.external_timing (source_id, device_id, workload, workload_bytes, time_ms)
    SELECT ms.source_id, md.device_id, t.workload, t.workload_bytes, t.time_ms
    FROM src.external_timing t
    JOIN src.external_source ss ON ss.source_id = t.source_id JOIN main.external_source ms ON ms.name = ss.name
    JOIN src.device sd ON sd.device_id = t.device_id JOIN main.device md ON md.fingerprint = sd.fingerprint
    WHERE true
    ON CONFLICT (source_id, device_id, workload) DO NOTHING)");

  // Runs new to the target, with everything that hangs off them; a temp table maps their ids.
  db.exec("DROP TABLE IF EXISTS temp.run_map");
  db.exec("CREATE TEMP TABLE run_map (src_id INTEGER PRIMARY KEY, dst_id INTEGER)");
  const std::int64_t new_runs = insert(R"(
    INSERT INTO temp.run_map (src_id) SELECT run_id FROM src.run WHERE uuid NOT IN (SELECT uuid FROM main.run))");
  c.runs_skipped = db.scalar_int(for_alias("SELECT count(*) FROM src.run", alias)) - new_runs;
  c.added["run"] = insert(R"(
    INSERT INTO main.run (uuid, kind, device_id, host, os, tool_version, git_revision, kernel_hash, build_options,
      platform, driver_version, seed, parameters, started_at, finished_at, status, status_reason)
    SELECT r.uuid, r.kind, md.device_id, r.host, r.os, r.tool_version, r.git_revision, r.kernel_hash,
      r.build_options, r.platform, r.driver_version, r.seed, r.parameters, r.started_at, r.finished_at, r.status,
      r.status_reason
    FROM src.run r JOIN temp.run_map map ON map.src_id = r.run_id
    LEFT JOIN src.device sd ON sd.device_id = r.device_id LEFT JOIN main.device md ON md.fingerprint = sd.fingerprint
    ORDER BY r.run_id)");
  db.exec(for_alias(R"(UPDATE temp.run_map SET dst_id = (SELECT m.run_id FROM main.run m JOIN src.run s ON s.uuid = m.uuid
                                           WHERE s.run_id = temp.run_map.src_id))", alias));
  c.added["device_measurement"] = insert(R"(
    INSERT INTO main.device_measurement (run_id, device_id, metric, width, unit, status, reason, value, min_value,
      max_value, mad, cv, n, timer, bytes_per_launch, flops_per_launch, high_variance, samples)
    SELECT map.dst_id, md.device_id, x.metric, x.width, x.unit, x.status, x.reason, x.value, x.min_value,
      x.max_value, x.mad, x.cv, x.n, x.timer, x.bytes_per_launch, x.flops_per_launch, x.high_variance, x.samples
    FROM src.device_measurement x JOIN temp.run_map map ON map.src_id = x.run_id
    JOIN src.device sd ON sd.device_id = x.device_id JOIN main.device md ON md.fingerprint = sd.fingerprint)");

  db.exec("DROP TABLE IF EXISTS temp.result_map");
  db.exec("CREATE TEMP TABLE result_map (src_id INTEGER PRIMARY KEY, dst_id INTEGER)");
  db.exec(for_alias(R"(INSERT INTO temp.result_map (src_id) SELECT cr.result_id FROM src.config_result cr
             JOIN temp.run_map map ON map.src_id = cr.run_id)", alias));
  c.added["config_result"] = insert(R"(
    INSERT INTO main.config_result (run_id, volume_id, configuration_id, seq, status, reason, n, median_ms, min_ms,
      mad_ms, mean_ms, outliers, samples_taken, rays_terminated, bricks_skipped, finished_at, rays, bricks_visited,
      working_set_bytes)
    SELECT map.dst_id, mv.volume_id, mc.configuration_id, cr.seq, cr.status, cr.reason, cr.n, cr.median_ms,
      cr.min_ms, cr.mad_ms, cr.mean_ms, cr.outliers, cr.samples_taken, cr.rays_terminated, cr.bricks_skipped,
      cr.finished_at, cr.rays, cr.bricks_visited, cr.working_set_bytes
    FROM src.config_result cr JOIN temp.run_map map ON map.src_id = cr.run_id
    JOIN src.volume sv ON sv.volume_id = cr.volume_id JOIN main.volume mv ON mv.content_hash = sv.content_hash
    JOIN src.configuration sc ON sc.configuration_id = cr.configuration_id
    JOIN main.configuration mc ON mc.config_hash = sc.config_hash
    ORDER BY cr.result_id)");
  db.exec(for_alias(R"(UPDATE temp.result_map SET dst_id = (
               SELECT m.result_id FROM main.config_result m JOIN src.config_result s
                 ON s.seq = m.seq JOIN temp.run_map map ON map.src_id = s.run_id AND map.dst_id = m.run_id
               JOIN src.volume sv ON sv.volume_id = s.volume_id JOIN main.volume mv ON mv.volume_id = m.volume_id
               WHERE s.result_id = temp.result_map.src_id AND sv.content_hash = mv.content_hash))", alias));
  c.added["sample"] = insert(R"(
    INSERT INTO main.sample (result_id, idx, ms, outlier)
    SELECT map.dst_id, s.idx, s.ms, s.outlier FROM src.sample s JOIN temp.result_map map ON map.src_id = s.result_id)");
  c.added["anchor_result"] = insert(R"(
    INSERT INTO main.anchor_result (run_id, volume_id, after_seq, n, median_ms, mad_ms, finished_at)
    SELECT map.dst_id, mv.volume_id, a.after_seq, a.n, a.median_ms, a.mad_ms, a.finished_at
    FROM src.anchor_result a JOIN temp.run_map map ON map.src_id = a.run_id
    JOIN src.volume sv ON sv.volume_id = a.volume_id JOIN main.volume mv ON mv.content_hash = sv.content_hash)");
  db.exec("DROP TABLE temp.run_map");
  db.exec("DROP TABLE temp.result_map");
  return c;
}

}  // namespace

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
