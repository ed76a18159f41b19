#pragma once
// Micro-benchmark results (device_measurement), one row per metric and width of a run; bench/ makes them.
#include <cstdint>
#include <optional>
#include <string>

#include "store/database.hpp"

namespace volperf::store {

struct MeasurementRow {
  std::string metric;
  std::int64_t width = 1;
  std::string unit, status;
  std::optional<std::string> reason;
  std::optional<double> value, min_value, max_value, mad, cv;
  std::int64_t n = 0;
  std::string timer;
  std::optional<std::int64_t> bytes_per_launch, flops_per_launch;
  bool high_variance = false;
  std::optional<std::string> samples_json;
};
void insert_measurement(const Database& db, std::int64_t run_id, std::int64_t device_id, const MeasurementRow& row);

// The collector's measurement of a frame that takes no sample (a launch over the run's whole image whose
// rays are all set up, clipped to an empty region and written): the fixed cost every split part pays on
// top of its work, which whole-volume frames cannot separate from their work. In ms at the run's image.
inline constexpr const char* empty_frame_metric = "empty_frame";
bool has_measurement(const Database& db, std::int64_t run_id, const std::string& metric);

struct LatestMeasurement {
  double value = 0;
  std::string run_uuid, measured_at;
};
// The best ok value of the metrics matching the LIKE `pattern` (escape '\') in the device's newest run
// that has one.
std::optional<LatestMeasurement> latest_measurement(const Database& db, const std::string& fingerprint,
                                                    const std::string& pattern);

}  // namespace volperf::store
