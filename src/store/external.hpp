#pragma once
// Import of measurements made elsewhere (published cross-GPU timings, other tools) into device,
// external_source and external_timing. Reading validates everything before the database is opened;
// writing happens in one transaction, so a failed import leaves the database as it was.
//
// DEVICES.csv: device,vendor,name,device_type,stream_processors,bandwidth_gbs,boost_clock_mhz,fp32_gflops
//              [,architecture,vram_gb,price_usd]
// TIMINGS.csv: device,workload,time_ms[,workload_bytes]
// AIWC timings (Johnston & Milthorpe, HPCS 2018): application,kernel,size,device,kernel_time,
//              total_memory_footprint_bytes,... -> workload "application/kernel/size".
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "store/database.hpp"

namespace volperf::store {

struct ExternalDevice {
  std::string key, vendor, name, device_type;
  std::optional<std::string> architecture;
  std::int64_t stream_processors = 0, boost_clock_mhz = 0;
  double bandwidth_gbs = 0, fp32_gflops = 0;
  std::optional<double> vram_gb, price_usd;
};

struct ExternalTiming {
  std::string device, workload;
  double time_ms = 0;
  std::optional<std::int64_t> workload_bytes;
};

enum class TimingFormat {
  Plain,  // device,workload,time_ms[,workload_bytes]; a timing of an unknown device is an error
  Aiwc,   // the AIWC layout; timings of devices without a spec row (its CPUs) are skipped with a warning
};

struct ExternalData {
  std::string source, description;
  std::vector<ExternalDevice> devices;
  std::vector<ExternalTiming> timings;
  nlohmann::json files = nlohmann::json::array();  // path, FNV-1a 64 of the content, rows
  std::vector<std::string> warnings;
};

ExternalData read_external(const std::string& devices_csv, const std::string& timings_csv, TimingFormat format);

struct ImportCounts {
  int devices_added = 0, devices_updated = 0, timings = 0;
};

// The fingerprint an imported device gets: stable, so a re-import updates rather than duplicates.
std::string import_fingerprint(const std::string& source, const std::string& device_key);

// Writes one source in one transaction. An existing source of that name is an input error unless
// replace is set, in which case its timings are replaced.
ImportCounts write_external(const Database& db, const ExternalData& data, bool replace);

}  // namespace volperf::store
