// device_measurement rows, the latest figures per device, and the JSON shapes of results.
#include "bench/bench.hpp"
#include "store/measurements.hpp"

namespace volperf::bench {

void store_result(const store::Database& db, std::int64_t run_id, std::int64_t device_id, const BenchResult& r) {
  const bool ok = r.ok();
  std::optional<std::string> reason = r.reason.empty() ? std::nullopt : std::optional(r.reason);
  std::optional<std::string> samples = r.samples.empty() ? std::nullopt : std::optional(nlohmann::json(r.samples).dump());
  auto as_int = [](const std::optional<std::uint64_t>& v) {
    return v ? std::optional<std::int64_t>(std::int64_t(*v)) : std::nullopt;
  };
  store::insert_measurement(db, run_id, device_id,
                            {r.metric, r.width, r.unit, r.status, reason, r.value, r.min, r.max, r.mad, r.cv,
                             std::int64_t(ok ? r.n : 0), r.timer, as_int(r.bytes_per_launch),
                             as_int(r.flops_per_launch), r.high_variance(), samples});
}

namespace {

// The best ok value of the metrics matching `pattern` in the newest run that has one.
std::optional<MeasuredFigure> latest_figure(const store::Database& db, const std::string& fingerprint,
                                            const std::string& pattern) {
  const auto m = store::latest_measurement(db, fingerprint, pattern);
  if (!m) return std::nullopt;
  return MeasuredFigure{m->value, m->run_uuid, m->measured_at};
}

}  // namespace

std::optional<MeasuredFigures> latest_figures(const store::Database& db, const std::string& fingerprint) {
  MeasuredFigures f;
  f.bandwidth_gbs = latest_figure(db, fingerprint, "bandwidth\\_%");
  f.fp32_gflops = latest_figure(db, fingerprint, "fp32\\_mad");
  f.launch_latency_us = latest_figure(db, fingerprint, "launch\\_latency");
  for (const auto* figure : {&f.bandwidth_gbs, &f.fp32_gflops, &f.launch_latency_us})
    if (*figure && (*figure)->measured_at > f.measured_at) {
      f.measured_at = (*figure)->measured_at;
      f.run_uuid = (*figure)->run_uuid;
    }
  if (f.run_uuid.empty()) return std::nullopt;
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
