#pragma once
// volperf collect: for each device, the micro-benchmarks, then for each volume the same deterministic
// configuration sequence, each configuration rendered for a time budget after warm-up. Every finished
// configuration is one transaction (its median, MAD, count and raw samples), so an interruption loses at
// most the configuration in progress and --resume continues where the run stopped.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "store/database.hpp"

namespace volperf::collect {

struct CollectOptions {
  std::string device_selector;             // as --device; "all" for every device
  std::vector<std::string> volume_paths;   // files or directories of volume headers
  int configs = 20;
  std::uint64_t seed = 1;
  int width = 512, height = 512;
  double budget_ms = 500;  // wall time per configuration after warm-up (thesis: 0.5 s)
  int min_reps = 5;        // timed frames per configuration at least ...
  int max_reps = 1000;     // ... and at most
  int warmup = 2;          // untimed frames first
  int rounds = 5;          // the budget in this many slices, interleaved over the volume's configurations
  bool bench = true;       // micro-benchmarks first
  bool bench_quick = false;
  int split = 0;  // > 0: also render every configuration kd-split into this many parts (schema 13)
  double noise_threshold = 0.1;  // for the volume statistics stored with the volumes
  std::optional<std::string> resume;  // run UUID, or "latest"
  // Settings options given on the command line ("--image", ...): with resume they are refused, since a
  // resumed run keeps the settings it started with.
  std::vector<std::string> settings_given;
};

struct VolumeAverage {
  std::string device, device_fingerprint, volume, volume_hash;
  double mean_ms = 0;    // mean over configurations of the per-configuration median
  double spread_ms = 0;  // 95 % half-width of that mean: per-configuration MADs and counts, plus drift
  double drift_rel = 0;  // relative standard deviation of the drift probes (first configuration re-timed)
  int anchors = 0;       // measurements of the first configuration, the drift probes included
  int configs = 0, failed_configs = 0;
};

struct RunOutcome {
  std::string run_uuid, device, status;
  std::int64_t run_id = 0;
  int configs_done = 0, configs_total = 0;
  std::vector<VolumeAverage> averages;
};

std::vector<RunOutcome> collect(const store::Database& db, const CollectOptions& options);

// Averages of one run as stored (used for the report of resumed and finished runs alike).
std::vector<VolumeAverage> run_averages(const store::Database& db, std::int64_t run_id);

nlohmann::json to_json(const RunOutcome& outcome);

}  // namespace volperf::collect
