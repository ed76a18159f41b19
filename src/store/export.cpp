#include "store/export.hpp"

#include <map>
#include <stdexcept>

namespace volperf::store {

namespace {

// Each export is one query; its column names are the CSV header and the JSON field names.
const std::map<std::string, std::string>& queries() {
  static const std::map<std::string, std::string> q = {
      {"averages", R"(
        SELECT r.uuid AS run, r.host, r.status AS run_status, r.started_at, d.fingerprint AS device_fingerprint,
               d.vendor, d.name AS device, v.name AS volume, v.content_hash AS volume_hash, v.dim_x, v.dim_y,
               v.dim_z, v.bits, v.file_bytes, json_extract(r.parameters, '$.image[0]') AS image_width,
               json_extract(r.parameters, '$.image[1]') AS image_height, a.mean_ms, a.configs
        FROM volume_average a JOIN run r USING (run_id) JOIN device d ON d.device_id = r.device_id
        JOIN volume v ON v.volume_id = a.volume_id ORDER BY r.started_at, d.name, v.name)"},
      {"configs", R"(
        SELECT r.uuid AS run, d.name AS device, v.name AS volume, cr.seq, c.config_hash, cr.status, cr.reason,
               cr.n, cr.median_ms, cr.min_ms, cr.mad_ms, cr.mean_ms, cr.outliers, cr.samples_taken,
               cr.rays_terminated, cr.bricks_skipped, cr.rays, cr.bricks_visited, cr.working_set_bytes,
               cr.kernel_variant, cr.volume_path, cr.tf_path, c.params
        FROM config_result cr JOIN run r USING (run_id) JOIN device d ON d.device_id = r.device_id
        JOIN volume v ON v.volume_id = cr.volume_id JOIN configuration c USING (configuration_id)
        ORDER BY r.started_at, v.name, cr.seq)"},
      {"samples", R"(
        SELECT r.uuid AS run, d.name AS device, v.name AS volume, cr.seq, c.config_hash, s.idx, s.ms, s.outlier
        FROM sample s JOIN config_result cr USING (result_id) JOIN run r USING (run_id)
        JOIN device d ON d.device_id = r.device_id JOIN volume v ON v.volume_id = cr.volume_id
        JOIN configuration c USING (configuration_id) ORDER BY r.started_at, v.name, cr.seq, s.idx)"},
      {"devices", R"(
        SELECT fingerprint, fingerprint_rule, origin, vendor, name, device_type, architecture, compute_units,
               stream_processors, stream_processor_rule, max_clock_mhz, global_mem_bytes, max_alloc_bytes,
               vendor_bandwidth_gbs, vendor_fp32_gflops, vram_gb, price_usd, first_seen
        FROM device ORDER BY vendor, name)"},
      {"measurements", R"(
        SELECT r.uuid AS run, r.started_at, d.fingerprint AS device_fingerprint, d.name AS device, m.metric,
               m.width, m.unit, m.status, m.reason, m.value, m.min_value, m.max_value, m.mad, m.cv, m.n, m.timer,
               m.high_variance
        FROM device_measurement m JOIN run r USING (run_id) JOIN device d ON d.device_id = m.device_id
        ORDER BY r.started_at, d.name, m.metric, m.width)"},
      {"runs", R"(
        SELECT r.uuid AS run, r.kind, d.fingerprint AS device_fingerprint, d.name AS device, r.host, r.os,
               r.tool_version, r.git_revision, r.kernel_hash, r.build_options, r.platform, r.driver_version,
               r.seed, r.parameters, r.started_at, r.finished_at, r.status, r.status_reason
        FROM run r LEFT JOIN device d ON d.device_id = r.device_id ORDER BY r.started_at)"},
      {"splits", R"(
        SELECT r.uuid AS run, d.name AS device, v.name AS volume, cr.seq, c.config_hash, s.parts, s.ghost_margin,
               s.n, s.composite_ms, s.slowest_part, s.slowest_ms, s.mean_part_ms, s.frame_ms, s.image_rmse, p.part,
               p.lo_x, p.lo_y, p.lo_z, p.hi_x, p.hi_y, p.hi_z, p.voxels, p.bytes, p.kernel_ms, p.rays, p.samples,
               p.bricks_visited, p.working_set_bytes
        FROM split_part p JOIN split_result s USING (split_id) JOIN config_result cr USING (result_id)
        JOIN run r USING (run_id) JOIN device d ON d.device_id = r.device_id JOIN volume v ON v.volume_id = cr.volume_id
        JOIN configuration c USING (configuration_id) ORDER BY r.started_at, v.name, cr.seq, s.parts, p.part)"},
      {"external", R"(
        SELECT s.name AS source, d.name AS device, d.vendor, t.workload, t.workload_bytes, t.time_ms
        FROM external_timing t JOIN external_source s USING (source_id) JOIN device d USING (device_id)
        ORDER BY s.name, d.name, t.workload)"},
  };
  return q;
}

}  // namespace

std::vector<std::string> export_names() {
  std::vector<std::string> names;
  for (const auto& [name, sql] : queries()) names.push_back(name);
  return names;
}

Statement export_query(const Database& db, const std::string& what) {
  const auto it = queries().find(what);
  if (it == queries().end()) throw std::out_of_range("no export named '" + what + "'");
  return db.prepare(it->second);
}

}  // namespace volperf::store
