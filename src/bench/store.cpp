// device_measurement rows, the latest figures per device, and the JSON shapes of results.
#include "bench/bench.hpp"

namespace volperf::bench {

void store_result(const store::Database& db, std::int64_t run_id, std::int64_t device_id, const BenchResult& r) {
  const bool ok = r.ok();
  std::optional<std::string> reason = r.reason.empty() ? std::nullopt : std::optional(r.reason);
  std::optional<std::string> samples = r.samples.empty() ? std::nullopt : std::optional(nlohmann::json(r.samples).dump());
  auto as_int = [](const std::optional<std::uint64_t>& v) {
    return v ? std::optional<std::int64_t>(std::int64_t(*v)) : std::nullopt;
  };
  db.prepare(R"(
    INSERT INTO device_measurement (run_id, device_id, metric, width, unit, status, reason, value, min_value,
                                    max_value, mad, cv, n, timer, bytes_per_launch, flops_per_launch,
                                    high_variance, samples)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?))")
      .bind_all(run_id, device_id, r.metric, r.width, r.unit, r.status, reason, r.value, r.min, r.max, r.mad, r.cv,
                std::int64_t(ok ? r.n : 0), r.timer, as_int(r.bytes_per_launch), as_int(r.flops_per_launch),
                std::int64_t(r.high_variance() ? 1 : 0), samples)
      .run();
}

std::optional<MeasuredFigures> latest_figures(const store::Database& db, const std::string& fingerprint) {
  // All figures come from one run, the newest with any ok measurement of this device, so they are
  // comparable with each other.
  auto run = db.prepare(R"(
    SELECT r.run_id, r.uuid, coalesce(r.finished_at, r.started_at)
    FROM device_measurement m JOIN device d ON d.device_id = m.device_id JOIN run r ON r.run_id = m.run_id
    WHERE d.fingerprint = ? AND m.status = 'ok'
    ORDER BY r.started_at DESC, r.run_id DESC LIMIT 1)");
  run.bind_all(fingerprint);
  if (!run.step()) return std::nullopt;
  MeasuredFigures f;
  const std::int64_t run_id = run.int64(0);
  f.run_uuid = run.text(1);
  f.measured_at = run.text(2);
  auto figures = db.prepare(R"(
    SELECT max(CASE WHEN metric LIKE 'bandwidth\_%' ESCAPE '\' THEN value END),
           max(CASE WHEN metric = 'fp32_mad' THEN value END),
           max(CASE WHEN metric = 'launch_latency' THEN value END)
    FROM device_measurement m JOIN device d ON d.device_id = m.device_id
    WHERE m.run_id = ? AND d.fingerprint = ? AND m.status = 'ok')");
  figures.bind_all(run_id, fingerprint);
  figures.step();
  f.bandwidth_gbs = figures.real_or_null(0);
  f.fp32_gflops = figures.real_or_null(1);
  f.launch_latency_us = figures.real_or_null(2);
  return f;
}

nlohmann::json to_json(const BenchResult& r) {
  auto optional = [](const auto& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  nlohmann::json j = {
      {"metric", r.metric},
      {"width", r.width},
      {"value", optional(r.value)},
      {"unit", r.unit},
      {"status", r.status},
      {"min", optional(r.min)},
      {"max", optional(r.max)},
      {"mad", optional(r.mad)},
      {"cv", optional(r.cv)},
      {"high_variance", r.high_variance()},
      {"n", r.n},
      {"timer", r.timer},
      {"bytes_per_launch", optional(r.bytes_per_launch)},
      {"flops_per_launch", optional(r.flops_per_launch)},
      {"samples", r.samples},
      {"wall_s", r.wall_s},
  };
  if (!r.ok()) j["reason"] = r.reason;
  return j;
}

nlohmann::json to_json(const BenchReport& report) {
  auto optional = [](const auto& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  nlohmann::json results = nlohmann::json::array();
  for (const auto& r : report.results) results.push_back(to_json(r));
  return {{"device", report.device},
          {"bandwidth_gbs", optional(report.best_bandwidth_gbs)},
          {"fp32_gflops", optional(report.best_fp32_gflops)},
          {"launch_latency_us", optional(report.launch_latency_us)},
          {"results", results}};
}

}  // namespace volperf::bench
