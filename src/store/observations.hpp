#pragma once
// What the models learn from: devices with their vendor and measured figures, the averages of collect
// runs, and imported external timings (model/dataset.hpp turns them into a Dataset).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

// Per device_id: the highest successful bandwidth micro-benchmark, in GB/s.
std::map<std::int64_t, double> measured_bandwidths(const Database& db);
// Per device_id: the mean of its collect runs' empty-frame measurements (store/measurements.hpp), each
// scaled by pixels to `image_pixels` when given (a run without "image" in its parameters taken at
// `default_pixels`), as collected_averages scales times; devices without one are absent.
std::map<std::int64_t, double> empty_frame_times(const Database& db, std::optional<double> image_pixels,
                                                double default_pixels);

struct DeviceFacts {
  std::string fingerprint, name, vendor, device_type;
  std::optional<std::string> architecture;
  std::optional<double> stream_processors, max_clock_mhz, vendor_bandwidth_gbs, vendor_fp32_gflops;
};
std::optional<DeviceFacts> device_facts(const Database& db, std::int64_t device_id);

// Every device's memory and price as stored (OpenCL's figures, the catalog's VRAM), for the planner's limits.
struct DeviceMemory {
  std::string fingerprint;
  std::optional<double> global_mem_bytes, max_alloc_bytes, vram_gb, price_usd;
};
std::vector<DeviceMemory> device_memory(const Database& db);

// One (device, volume) of the complete or partial collect runs, their mean times averaged. With
// `image_pixels`, each run's time is scaled to that many pixels (a run without "image" in its parameters
// is taken at `default_pixels`). Ordered by volume name, volume id, device id.
struct CollectedAverage {
  std::int64_t device_id = 0, volume_id = 0;
  std::string volume;
  double file_bytes = 0, voxels = 0;
  std::optional<double> fill_fraction;
  double mean_ms = 0;
};
std::vector<CollectedAverage> collected_averages(const Database& db, std::optional<double> image_pixels,
                                                 double default_pixels);

// Imported timings, of one source or of all; ordered by source, workload, device id.
struct StoredExternalTiming {
  std::string source;
  std::int64_t device_id = 0;
  std::string workload;
  std::optional<double> workload_bytes;
  double time_ms = 0;
};
std::vector<StoredExternalTiming> external_timings(const Database& db, const std::optional<std::string>& source);

// The image size (pixels) most collect runs used; none without a run that records one.
std::optional<double> most_common_collect_pixels(const Database& db);

}  // namespace volperf::store
