#pragma once
// What a volume's content says about rendering cost before it is rendered: the value histogram, the
// thesis's fill (share of voxels above a noise threshold, §4.2.3) and the share of empty-space-skipping
// bricks that hold anything above it.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "volume/volume.hpp"

namespace volperf::volume {

// Normalised 0..1. Above the scanner noise floor of the shipped and Open SciVis CT sets (lobster's noise
// peaks at 16/255 and is gone by 23/255; engine's and bonsai's below that), below any structure a default
// ramp transfer function shows. Tooth's background (~78/255) is not noise by this rule and counts as fill.
inline constexpr double default_noise_threshold = 0.1;
inline constexpr unsigned default_brick_size = 16;  // the thesis's down-sampling factor for skipping
inline constexpr unsigned histogram_bins = 256;

struct VolumeStats {
  std::vector<std::uint64_t> histogram;  // histogram_bins bins over normalised [0, 1]; uint16 uses value >> 8
  double noise_threshold = default_noise_threshold;
  double fill_fraction = 0;              // voxels whose normalised value is > noise_threshold
  unsigned brick_size = default_brick_size;
  double brick_occupancy = 0;            // bricks (partial edge bricks count) whose maximum is > threshold
  std::array<std::uint32_t, 3> bricks{0, 0, 0};  // brick grid extent
  std::uint64_t voxels_above = 0, bricks_occupied = 0, bricks_total = 0;
  double mean = 0;                       // normalised mean value
};

// Throws Error(Usage) for a threshold outside [0, 1) or a brick size outside 1..1024.
VolumeStats compute_stats(const Volume& volume, double noise_threshold = default_noise_threshold,
                          unsigned brick_size = default_brick_size);

struct Slab;

// The same statistics from a volume's slabs, in order (volume/slabs.hpp), in memory of the brick grid only:
// compute_stats is this over the whole volume as one slab. Throws as compute_stats.
class StatsAccumulator {
 public:
  StatsAccumulator(const std::array<std::uint32_t, 3>& dims, ValueType storage,
                   double noise_threshold = default_noise_threshold, unsigned brick_size = default_brick_size);
  void add(const Slab& slab);
  VolumeStats finish() const;
  const std::vector<std::uint16_t>& brick_max() const { return brick_max_; }  // per brick, storage units

 private:
  std::array<std::uint32_t, 3> dims_;
  ValueType storage_;
  VolumeStats s_;
  std::uint64_t cut_ = 0;
  std::array<std::uint32_t, 3> grid_{0, 0, 0};
  std::vector<std::uint16_t> brick_max_;
  std::vector<std::uint16_t> column_max_;  // per column, over the rows of the current brick row
  std::uint64_t sum_ = 0;
};

// Normalised value below which a fraction q of the voxels lie (histogram resolution: 1/256).
double histogram_quantile(const VolumeStats& stats, double q);

// Maximum stored value per brick, x fastest, for empty-space skipping.
struct BrickGrid {
  std::array<std::uint32_t, 3> dims{0, 0, 0};
  unsigned brick_size = default_brick_size;
  std::vector<std::uint16_t> max;  // in storage units (0..255 or 0..65535)
};
BrickGrid brick_maxima(const Volume& volume, unsigned brick_size = default_brick_size);

// FNV-1a 64 over dims, source type, storage type and the compact voxels (little-endian): the identity of a
// volume's data whatever file or header it came from. 16 hex digits.
std::string content_hash(const Volume& volume);

// The same hash from a volume's slabs, in order.
class ContentHasher {
 public:
  ContentHasher(const std::array<std::uint32_t, 3>& dims, ValueType source_type, ValueType storage);
  void add(const Slab& slab);
  std::string finish() const;

 private:
  std::uint64_t h_;
};

}  // namespace volperf::volume
