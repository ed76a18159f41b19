#pragma once
// Writes the rows every command shares: devices (by fingerprint) and runs (with provenance). Plain data
// in, so store/ never knows OpenCL: collect/records.hpp makes a DeviceRecord from a discovered device.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "store/database.hpp"

namespace volperf::store {

// One row of the device table as OpenCL reports it (origin 'opencl').
struct DeviceRecord {
  std::string fingerprint, fingerprint_rule, vendor, name;
  std::string device_type;  // device::to_string(DeviceType): "gpu", "cpu", ...
  std::int64_t compute_units = 0;
  std::optional<std::int64_t> stream_processors;  // none where no rule derives them
  std::string stream_processor_rule;
  std::int64_t max_clock_mhz = 0, global_mem_bytes = 0, local_mem_bytes = 0, max_alloc_bytes = 0;
  bool image_support = false;
};

// Inserts the device or refreshes its mutable attributes; returns its device_id.
std::int64_t upsert_device(const Database& db, const DeviceRecord& device);

struct RunStart {
  std::string kind;  // bench, collect, frame, render
  std::optional<std::int64_t> device_id;
  std::optional<std::string> platform, driver_version, build_options;
  std::optional<std::int64_t> seed;
  nlohmann::json parameters = nlohmann::json::object();
  std::optional<std::string> kernel_hash;  // device::kernel_source_hash() of the kernels the run uses
};

struct RunRow {
  std::int64_t run_id = 0;
  std::string uuid;
};

// A run in status 'running' with host, OS, tool version and git revision filled in.
RunRow begin_run(const Database& db, const RunStart& start);
void finish_run(const Database& db, std::int64_t run_id, const std::string& status,
                const std::optional<std::string>& reason = std::nullopt);

}  // namespace volperf::store
