#include "store/measurements.hpp"

namespace volperf::store {

void insert_measurement(const Database& db, std::int64_t run_id, std::int64_t device_id, const MeasurementRow& r) {
  db.prepare(R"(
    INSERT INTO device_measurement (run_id, device_id, metric, width, unit, status, reason, value, min_value,
                                    max_value, mad, cv, n, timer, bytes_per_launch, flops_per_launch,
                                    high_variance, samples)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?))")
      .bind_all(run_id, device_id, r.metric, r.width, r.unit, r.status, r.reason, r.value, r.min_value, r.max_value,
                r.mad, r.cv, r.n, r.timer, r.bytes_per_launch, r.flops_per_launch,
                std::int64_t(r.high_variance ? 1 : 0), r.samples_json)
      .run();
}

bool has_measurement(const Database& db, std::int64_t run_id, const std::string& metric) {
  Statement s = db.prepare("SELECT 1 FROM device_measurement WHERE run_id = ? AND metric = ? LIMIT 1");
  s.bind_all(run_id, metric);
  return s.step();
}

std::optional<LatestMeasurement> latest_measurement(const Database& db, const std::string& fingerprint,
                                                    const std::string& pattern) {
  Statement s = db.prepare(R"(
    SELECT max(m.value), r.uuid, coalesce(r.finished_at, r.started_at)
    FROM device_measurement m JOIN device d ON d.device_id = m.device_id JOIN run r ON r.run_id = m.run_id
    WHERE d.fingerprint = ? AND m.status = 'ok' AND m.metric LIKE ? ESCAPE '\'
    GROUP BY r.run_id ORDER BY r.started_at DESC, r.run_id DESC LIMIT 1)");
  s.bind_all(fingerprint, pattern);
  if (!s.step()) return std::nullopt;
  return LatestMeasurement{s.real(0), s.text(1), s.text(2)};
}

}  // namespace volperf::store
