#pragma once
// Where a report's data came from: every run, the OpenCL devices with their best measured figures, and the
// imported sources (report/summary.hpp's Provenance).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

struct RunSummary {
  std::string uuid, kind, device, host, started_at, finished_at, status, tool_version, git_revision;
  std::string image;         // "WxH" or ""
  std::int64_t results = 0;  // configuration results stored
};
// In start order; device "-" and finish/revision "" where missing.
std::vector<RunSummary> run_summaries(const Database& db);

struct DeviceSummary {
  std::string name, type, vendor, fingerprint;
  std::optional<double> measured_bandwidth_gbs, measured_fp32_gflops;
};
// The devices OpenCL reported (not the catalog's), by name.
std::vector<DeviceSummary> opencl_device_summaries(const Database& db);

struct SourceSummary {
  std::string name, description, imported_at;
  std::int64_t devices = 0, timings = 0;
};
std::vector<SourceSummary> external_source_summaries(const Database& db);

}  // namespace volperf::store
