#pragma once
// Split frames of collected configurations (schema 13): per (configuration result, parts) the frame's
// summary and per part its voxels, device bytes, kernel time and work, written by `collect --split N`.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

struct SplitPartRow {
  int part = 0;
  std::array<std::int64_t, 3> lo{}, hi{};
  std::int64_t voxels = 0, bytes = 0;
  double kernel_ms = 0;
  std::optional<double> rays, samples, bricks_visited, working_set_bytes;
};

struct SplitResult {
  // The configuration result it belongs to: (run, volume, sequence position); on reading also its keys.
  std::int64_t run_id = 0, volume_id = 0;
  int seq = 0;
  std::string run_uuid, volume_hash, config_hash;  // filled when read
  std::string device_fingerprint, volume_name;     // filled when read (the run's device, the volume)
  int parts = 0;
  int ghost_margin = 0;
  std::int64_t n = 0;
  double composite_ms = 0;
  int slowest_part = 0;
  double slowest_ms = 0, mean_part_ms = 0, frame_ms = 0;
  std::optional<double> image_rmse;
  std::optional<double> unsplit_ms;  // the configuration's own median, when read
  std::vector<SplitPartRow> part;
};

// Inserts a split of the stored result (run_id, volume_id, seq); the caller holds the transaction. Throws
// Error(Runtime) when that result is not stored; a second split of it with the same parts is refused by the
// schema (UNIQUE).
void insert_split_result(const Database& db, const SplitResult& split);

// Every stored split with its parts, ordered by run, volume, sequence position, parts.
std::vector<SplitResult> split_results(const Database& db);

}  // namespace volperf::store
