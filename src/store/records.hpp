#pragma once
// Writes the rows every command shares: devices (by fingerprint) and runs (with provenance).
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "device/discovery.hpp"
#include "store/database.hpp"

namespace volperf::store {

// Inserts the device or refreshes its mutable attributes; returns its device_id.
std::int64_t upsert_device(const Database& db, const device::DeviceInfo& info);

struct RunStart {
  std::string kind;  // bench, collect, frame, render
  std::optional<std::int64_t> device_id;
  std::optional<std::string> platform, driver_version, build_options;
  std::optional<std::int64_t> seed;
  nlohmann::json parameters = nlohmann::json::object();
};

struct RunRow {
  std::int64_t run_id = 0;
  std::string uuid;
};

// A run in status 'running' with host, OS, tool version, git revision and kernel hash filled in.
RunRow begin_run(const Database& db, const RunStart& start);
void finish_run(const Database& db, std::int64_t run_id, const std::string& status,
                const std::optional<std::string>& reason = std::nullopt);

}  // namespace volperf::store
