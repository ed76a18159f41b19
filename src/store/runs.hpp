#pragma once
// Finding and updating runs after they began (store/records.hpp begins and finishes them).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "store/database.hpp"

namespace volperf::store {

struct StoredRun {
  std::int64_t run_id = 0;
  std::string uuid, status;
  std::string parameters;  // the run's settings as JSON text
  std::string device_fingerprint, device_name;  // collect runs only
};

// The host's most recent collect run that is partial, running or failed; a collect run by UUID.
std::optional<StoredRun> latest_unfinished_collect_run(const Database& db, const std::string& host);
std::optional<StoredRun> find_collect_run(const Database& db, const std::string& uuid);
// (run_id, uuid) of every collect run.
std::vector<std::pair<std::int64_t, std::string>> collect_runs(const Database& db);

// The most recent complete frame run; a frame run by UUID (uuid and parameters filled in).
std::optional<StoredRun> latest_complete_frame_run(const Database& db);
std::optional<StoredRun> find_frame_run(const Database& db, const std::string& uuid);

// A resumed run is running again: no status reason, no finish time.
void reopen_run(const Database& db, std::int64_t run_id);
void set_run_parameters(const Database& db, std::int64_t run_id, const nlohmann::json& parameters);

}  // namespace volperf::store
