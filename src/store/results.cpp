#include "store/results.hpp"

#include "core/util.hpp"
#include "store/measurements.hpp"

namespace volperf::store {

std::int64_t configuration_id(const Database& db, const std::string& hash, const std::string& params_json) {
  db.prepare("INSERT INTO configuration (config_hash, params) VALUES (?, ?) ON CONFLICT (config_hash) DO NOTHING")
      .bind_all(hash, params_json)
      .run();
  Statement s = db.prepare("SELECT configuration_id FROM configuration WHERE config_hash = ?");
  s.bind_all(hash);
  s.step();
  return s.int64(0);
}

void insert_config_result(const Database& db, const ConfigResultRow& r) {
  Statement insert = db.prepare(R"(
    INSERT INTO config_result (run_id, volume_id, configuration_id, seq, status, reason, n, median_ms, min_ms,
                               mad_ms, mean_ms, outliers, samples_taken, rays_terminated, bricks_skipped,
                               finished_at, rays, bricks_visited, working_set_bytes, kernel_variant, volume_path,
                               tf_path)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?))");
  insert.bind_all(r.run_id, r.volume_id, r.configuration_id, r.seq, std::string(r.ok ? "ok" : "failed"), r.reason,
                  r.n, r.median_ms, r.min_ms, r.mad_ms, r.mean_ms, r.outliers, r.samples_taken, r.rays_terminated,
                  r.bricks_skipped, util::utc_now_iso8601(), r.rays, r.bricks_visited, r.working_set_bytes,
                  r.kernel_variant, r.volume_path, r.tf_path);
  insert.run();
  const std::int64_t result_id = db.last_insert_id();
  Statement sample = db.prepare("INSERT INTO sample (result_id, idx, ms, outlier) VALUES (?, ?, ?, ?)");
  for (std::size_t i = 0; i < r.samples_ms.size(); ++i) {
    sample.reset();
    sample.bind_all(result_id, std::int64_t(i), r.samples_ms[i], std::int64_t(r.sample_outliers[i] ? 1 : 0)).run();
  }
}

void insert_anchor(const Database& db, const AnchorRow& a) {
  db.prepare(R"(INSERT INTO anchor_result (run_id, volume_id, after_seq, n, median_ms, mad_ms, finished_at)
                VALUES (?, ?, ?, ?, ?, ?, ?) ON CONFLICT DO NOTHING)")
      .bind_all(a.run_id, a.volume_id, a.after_seq, a.n, a.median_ms, a.mad_ms, util::utc_now_iso8601())
      .run();
}

bool has_device_measurements(const Database& db, std::int64_t run_id) {
  // The micro-benchmarks' rows: the collector's empty frame is not one of them.
  Statement s = db.prepare("SELECT count(*) FROM device_measurement WHERE run_id = ? AND metric <> ?");
  s.bind_all(run_id, std::string(empty_frame_metric));
  s.step();
  return s.int64(0) > 0;
}

int config_result_count(const Database& db, std::int64_t run_id) {
  Statement s = db.prepare("SELECT count(*) FROM config_result WHERE run_id = ?");
  s.bind_all(run_id);
  s.step();
  return int(s.int64(0));
}

std::set<int> stored_sequence_numbers(const Database& db, std::int64_t run_id, std::int64_t volume_id) {
  Statement s = db.prepare("SELECT seq FROM config_result WHERE run_id = ? AND volume_id = ?");
  s.bind_all(run_id, volume_id);
  std::set<int> out;
  while (s.step()) out.insert(int(s.int64(0)));
  return out;
}

std::vector<RunResult> run_results(const Database& db, std::int64_t run_id) {
  Statement s = db.prepare(R"(
    SELECT d.name, d.fingerprint, v.name, v.content_hash, cr.status, cr.median_ms, cr.mad_ms, cr.n
    FROM config_result cr JOIN run r USING (run_id) JOIN device d ON d.device_id = r.device_id
    JOIN volume v ON v.volume_id = cr.volume_id WHERE cr.run_id = ? ORDER BY v.name, v.content_hash, cr.seq)");
  s.bind_all(run_id);
  std::vector<RunResult> out;
  while (s.step())
    out.push_back({s.text(0), s.text(1), s.text(2), s.text(3), s.text(4), s.real_or_null(5).value_or(0),
                   s.real_or_null(6).value_or(0), s.int64(7)});
  return out;
}

std::vector<double> anchor_medians(const Database& db, std::int64_t run_id, const std::string& volume_hash) {
  Statement s = db.prepare(R"(
    SELECT cr.median_ms FROM config_result cr JOIN volume v USING (volume_id)
    WHERE cr.run_id = ?1 AND v.content_hash = ?2 AND cr.seq = 0 AND cr.status = 'ok'
    UNION ALL
    SELECT a.median_ms FROM anchor_result a JOIN volume v USING (volume_id)
    WHERE a.run_id = ?1 AND v.content_hash = ?2)");
  s.bind_all(run_id, volume_hash);
  std::vector<double> medians;
  while (s.step()) medians.push_back(s.real(0));
  return medians;
}

}  // namespace volperf::store
