#include "store/provenance.hpp"

namespace volperf::store {

std::vector<RunSummary> run_summaries(const Database& db) {
  Statement s = db.prepare(R"(
    SELECT r.uuid, r.kind, coalesce(d.name, '-'), r.host, r.started_at, coalesce(r.finished_at, ''), r.status,
           r.tool_version, coalesce(r.git_revision, ''),
           coalesce(json_extract(r.parameters, '$.image[0]') || 'x' || json_extract(r.parameters, '$.image[1]'), ''),
           (SELECT count(*) FROM config_result cr WHERE cr.run_id = r.run_id)
    FROM run r LEFT JOIN device d USING (device_id)
    ORDER BY r.started_at, r.run_id)");
  std::vector<RunSummary> out;
  while (s.step())
    out.push_back({s.text(0), s.text(1), s.text(2), s.text(3), s.text(4), s.text(5), s.text(6), s.text(7), s.text(8),
                   s.text(9), s.int64(10)});
  return out;
}

std::vector<DeviceSummary> opencl_device_summaries(const Database& db) {
  Statement s = db.prepare(R"(
    SELECT d.name, d.device_type, d.vendor, d.fingerprint,
           (SELECT max(value) FROM device_measurement m WHERE m.device_id = d.device_id AND m.status = 'ok'
              AND m.unit = 'GB/s' AND m.metric LIKE 'bandwidth%'),
           (SELECT max(value) FROM device_measurement m WHERE m.device_id = d.device_id AND m.status = 'ok'
              AND m.metric LIKE 'fp32%')
    FROM device d WHERE d.origin = 'opencl' ORDER BY d.name)");
  std::vector<DeviceSummary> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2), s.text(3), s.real_or_null(4), s.real_or_null(5)});
  return out;
}

std::vector<SourceSummary> external_source_summaries(const Database& db) {
  Statement s = db.prepare(R"(
    SELECT s.name, coalesce(s.description, ''), s.imported_at, count(DISTINCT t.device_id), count(t.timing_id)
    FROM external_source s LEFT JOIN external_timing t USING (source_id) GROUP BY s.source_id ORDER BY s.name)");
  std::vector<SourceSummary> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2), s.int64(3), s.int64(4)});
  return out;
}

}  // namespace volperf::store
