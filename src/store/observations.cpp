#include "store/observations.hpp"

#include "store/measurements.hpp"
#include "store/run_pixels.hpp"

namespace volperf::store {

std::map<std::int64_t, double> measured_bandwidths(const Database& db) {
  Statement s = db.prepare(
      "SELECT device_id, max(value) FROM device_measurement WHERE status = 'ok' AND unit = 'GB/s' "
      "AND metric LIKE 'bandwidth%' GROUP BY device_id");
  std::map<std::int64_t, double> out;
  while (s.step()) out[s.int64(0)] = s.real(1);
  return out;
}

std::map<std::int64_t, double> empty_frame_times(const Database& db, std::optional<double> image_pixels,
                                                double default_pixels) {
  Statement s = db.prepare(R"(
    SELECT m.device_id, avg(CASE WHEN ?1 IS NULL THEN m.value ELSE m.value * ?1 / )" + run_image_pixels_sql + R"( END)
    FROM device_measurement m JOIN run r USING (run_id)
    WHERE m.metric = ?3 AND m.status = 'ok' AND r.kind = 'collect' AND r.status IN ('complete', 'partial')
    GROUP BY m.device_id)");
  s.bind_all(image_pixels, default_pixels, std::string(empty_frame_metric));
  std::map<std::int64_t, double> out;
  while (s.step()) out[s.int64(0)] = s.real(1);
  return out;
}

std::optional<DeviceFacts> device_facts(const Database& db, std::int64_t device_id) {
  Statement s = db.prepare(
      "SELECT fingerprint, name, vendor, device_type, architecture, stream_processors, max_clock_mhz, "
      "vendor_bandwidth_gbs, vendor_fp32_gflops FROM device WHERE device_id = ?");
  s.bind_all(device_id);
  if (!s.step()) return std::nullopt;
  return DeviceFacts{s.text(0),         s.text(1),         s.text(2),         s.text(3),        s.text_or_null(4),
                     s.real_or_null(5), s.real_or_null(6), s.real_or_null(7), s.real_or_null(8)};
}

std::vector<DeviceMemory> device_memory(const Database& db) {
  Statement s = db.prepare("SELECT fingerprint, global_mem_bytes, max_alloc_bytes, vram_gb, price_usd FROM device");
  std::vector<DeviceMemory> out;
  while (s.step()) out.push_back({s.text(0), s.real_or_null(1), s.real_or_null(2), s.real_or_null(3), s.real_or_null(4)});
  return out;
}

std::vector<CollectedAverage> collected_averages(const Database& db, std::optional<double> image_pixels,
                                                 double default_pixels) {
  // Several collect runs of one device and volume are averaged into one observation.
  Statement s = db.prepare(R"(
    SELECT va.device_id, v.volume_id, v.name, v.file_bytes, v.dim_x * v.dim_y * v.dim_z, v.fill_fraction,
           avg(CASE WHEN ?1 IS NULL THEN va.mean_ms ELSE va.mean_ms * ?1 / )" + run_image_pixels_sql + R"( END)
    FROM volume_average va JOIN run r USING (run_id) JOIN volume v USING (volume_id)
    WHERE r.kind = 'collect' AND r.status IN ('complete', 'partial') AND va.device_id IS NOT NULL
    GROUP BY va.device_id, v.volume_id
    ORDER BY v.name, v.volume_id, va.device_id)");
  s.bind(1, image_pixels);
  s.bind(2, default_pixels);
  std::vector<CollectedAverage> out;
  while (s.step())
    out.push_back({s.int64(0), s.int64(1), s.text(2), s.real(3), s.real(4), s.real_or_null(5), s.real(6)});
  return out;
}

std::vector<StoredExternalTiming> external_timings(const Database& db, const std::optional<std::string>& source) {
  Statement s = db.prepare(R"(
    SELECT src.name, t.device_id, t.workload, t.workload_bytes, t.time_ms
    FROM external_timing t JOIN external_source src USING (source_id)
    WHERE ?1 IS NULL OR src.name = ?1
    ORDER BY src.name, t.workload, t.device_id)");
  s.bind(1, source);
  std::vector<StoredExternalTiming> out;
  while (s.step()) out.push_back({s.text(0), s.int64(1), s.text(2), s.real_or_null(3), s.real(4)});
  return out;
}

std::optional<double> most_common_collect_pixels(const Database& db) {
  Statement s = db.prepare(R"(
    SELECT json_extract(parameters, '$.image[0]') * json_extract(parameters, '$.image[1]') AS px, count(*) AS n
    FROM run WHERE kind = 'collect' AND parameters IS NOT NULL AND json_valid(parameters)
    GROUP BY px HAVING px IS NOT NULL ORDER BY n DESC, px DESC LIMIT 1)");
  if (!s.step()) return std::nullopt;
  return s.real(0);
}

}  // namespace volperf::store
