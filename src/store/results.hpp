#pragma once
// The collector's rows: configurations (shared with frame), per-configuration results with their samples,
// drift anchors, and what a resumed run has already stored.
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

// The configuration with this canonical hash, inserted with its parameters the first time it is seen.
std::int64_t configuration_id(const Database& db, const std::string& config_hash, const std::string& params_json);

struct ConfigResultRow {
  std::int64_t run_id = 0, volume_id = 0, configuration_id = 0;
  int seq = 0;
  bool ok = true;
  std::optional<std::string> reason;  // why it failed
  std::int64_t n = 0;                 // timed frames (0 when failed)
  std::optional<double> median_ms, min_ms, mad_ms, mean_ms;
  std::int64_t outliers = 0;
  // From the untimed counters frame, where there was one.
  std::optional<std::int64_t> samples_taken, rays_terminated, bricks_skipped, rays, bricks_visited, working_set_bytes;
  // The kernel variant and volume path it was timed with (schema 12; render/probe chooses them).
  std::optional<std::string> kernel_variant, volume_path, tf_path;
  std::vector<double> samples_ms;
  std::vector<bool> sample_outliers;
};
// The result and its samples; the caller holds the transaction.
void insert_config_result(const Database& db, const ConfigResultRow& row);

struct AnchorRow {
  std::int64_t run_id = 0, volume_id = 0;
  int after_seq = 0;
  std::int64_t n = 0;
  double median_ms = 0, mad_ms = 0;
};
// A drift probe; a second one at the same position (a resumed run) is ignored.
void insert_anchor(const Database& db, const AnchorRow& row);

// What a resumed run has: benchmark rows, configurations, and the sequence positions of one volume.
bool has_device_measurements(const Database& db, std::int64_t run_id);
int config_result_count(const Database& db, std::int64_t run_id);
std::set<int> stored_sequence_numbers(const Database& db, std::int64_t run_id, std::int64_t volume_id);

// One stored configuration result of a run with its device and volume, ordered by volume (name, hash)
// and sequence position.
struct RunResult {
  std::string device, device_fingerprint, volume, volume_hash, status;
  double median_ms = 0, mad_ms = 0;  // 0 where the configuration failed
  std::int64_t n = 0;
};
std::vector<RunResult> run_results(const Database& db, std::int64_t run_id);
// The medians of a volume's first configuration in a run: the timing itself and every drift anchor.
std::vector<double> anchor_medians(const Database& db, std::int64_t run_id, const std::string& volume_hash);

}  // namespace volperf::store
