#pragma once
// Volumes in the database, keyed by content hash: adding the same voxels again (from any file or header)
// updates that one row instead of adding another. Plain data in, so store/ never reads volume files:
// collect/records.hpp makes a VolumeRecord from a loaded volume and its statistics.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

// What identifies a volume and its file: the columns both writing and listing use.
struct VolumeFile {
  std::string content_hash, name, format;
  std::optional<std::string> path;
  std::array<std::int64_t, 3> dims{0, 0, 0};
  int bits = 0;
  std::string value_type;
  std::int64_t file_bytes = 0;
};

// One row of the volume table.
struct VolumeRecord : VolumeFile {
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  double value_min = 0, value_max = 0;
  double noise_threshold = 0, fill_fraction = 0;
  std::int64_t brick_size = 0;
  double brick_occupancy = 0;
  std::vector<std::uint64_t> histogram;
  std::optional<std::string> generator;  // JSON {kind, seed} of a generated volume
};

// Inserts or refreshes the volume and its statistics; returns its volume_id. Idempotent.
std::int64_t upsert_volume(const Database& db, const VolumeRecord& volume);

std::optional<std::int64_t> find_volume(const Database& db, const std::string& content_hash);
// (volume_id, name) of the volume with these voxels.
std::optional<std::pair<std::int64_t, std::string>> find_volume_name(const Database& db, const std::string& content_hash);

struct VolumeRow : VolumeFile {
  std::int64_t volume_id = 0;
  std::optional<double> fill_fraction, brick_occupancy, noise_threshold;
};
std::vector<VolumeRow> list_volumes(const Database& db);

}  // namespace volperf::store
