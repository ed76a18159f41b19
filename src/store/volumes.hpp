#pragma once
// Volumes in the database, keyed by content hash: adding the same voxels again (from any file or header)
// updates that one row instead of adding another.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/database.hpp"
#include "volume/stats.hpp"
#include "volume/volume.hpp"

namespace volperf::store {

// Inserts or refreshes the volume and its statistics; returns its volume_id. Idempotent.
std::int64_t upsert_volume(const Database& db, const volume::Volume& volume, const volume::VolumeStats& stats);
// The same with a hash computed earlier, so the voxels may already have been released.
std::int64_t upsert_volume(const Database& db, const volume::Volume& volume, const volume::VolumeStats& stats,
                           const std::string& content_hash);

std::optional<std::int64_t> find_volume(const Database& db, const std::string& content_hash);

struct VolumeRow {
  std::int64_t volume_id = 0;
  std::string content_hash, name, format;
  std::optional<std::string> path;
  std::array<std::int64_t, 3> dims{0, 0, 0};
  int bits = 0;
  std::string value_type;
  std::int64_t file_bytes = 0;
  std::optional<double> fill_fraction, brick_occupancy, noise_threshold;
};
std::vector<VolumeRow> list_volumes(const Database& db);

}  // namespace volperf::store
