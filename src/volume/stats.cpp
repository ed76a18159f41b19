#include "volume/stats.hpp"

#include <bit>
#include <cmath>

#include "core/error.hpp"
#include "core/util.hpp"

namespace volperf::volume {

namespace {

// One pass over the voxels: histogram, count above the cut and per-brick maxima together.
template <class T>
void scan(const Volume& v, const std::vector<T>& data, unsigned shift, std::uint64_t cut, VolumeStats& s,
          BrickGrid& grid) {
  const std::uint32_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2], bs = grid.brick_size;
  double sum = 0;
  std::uint64_t i = 0;
  for (std::uint32_t z = 0; z < nz; ++z)
    for (std::uint32_t y = 0; y < ny; ++y) {
      std::uint16_t* row = grid.max.data() + (std::uint64_t(z / bs) * grid.dims[1] + y / bs) * grid.dims[0];
      std::uint64_t row_sum = 0;
      for (std::uint32_t x = 0; x < nx; ++x, ++i) {
        const T value = data[i];
        ++s.histogram[value >> shift];
        s.voxels_above += value > cut;
        row_sum += value;
        std::uint16_t& m = row[x / bs];
        if (value > m) m = value;
      }
      sum += double(row_sum);
    }
  s.mean = v.voxel_count() ? sum / double(v.voxel_count()) / (sizeof(T) == 1 ? 255.0 : 65535.0) : 0.0;
}

BrickGrid empty_grid(const Volume& v, unsigned brick_size) {
  if (brick_size < 1 || brick_size > 1024) fail_usage("brick size must be 1..1024, not " + std::to_string(brick_size));
  BrickGrid g;
  g.brick_size = brick_size;
  for (int a = 0; a < 3; ++a) g.dims[a] = (v.dims[a] + brick_size - 1) / brick_size;
  g.max.assign(std::uint64_t(g.dims[0]) * g.dims[1] * g.dims[2], 0);
  return g;
}

}  // namespace

VolumeStats compute_stats(const Volume& v, double noise_threshold, unsigned brick_size) {
  if (!(noise_threshold >= 0 && noise_threshold < 1))
    fail_usage("noise threshold must be in [0, 1), not " + std::to_string(noise_threshold));
  VolumeStats s;
  s.noise_threshold = noise_threshold;
  s.brick_size = brick_size;
  s.histogram.assign(histogram_bins, 0);
  BrickGrid grid = empty_grid(v, brick_size);
  const bool wide = v.storage == ValueType::UInt16;
  // value / max > threshold  <=>  value > floor(threshold * max) for integer values.
  const std::uint64_t cut = std::uint64_t(std::floor(noise_threshold * (wide ? 65535.0 : 255.0)));
  if (wide) scan(v, v.data16, 8, cut, s, grid);
  else scan(v, v.data8, 0, cut, s, grid);
  s.bricks = grid.dims;
  s.bricks_total = grid.max.size();
  for (std::uint16_t m : grid.max) s.bricks_occupied += m > cut;
  s.fill_fraction = v.voxel_count() ? double(s.voxels_above) / double(v.voxel_count()) : 0.0;
  s.brick_occupancy = s.bricks_total ? double(s.bricks_occupied) / double(s.bricks_total) : 0.0;
  return s;
}

double histogram_quantile(const VolumeStats& s, double q) {
  std::uint64_t total = 0;
  for (auto c : s.histogram) total += c;
  if (total == 0) return 0;
  const double target = q * double(total);
  std::uint64_t running = 0;
  for (std::size_t b = 0; b < s.histogram.size(); ++b) {
    running += s.histogram[b];
    if (double(running) >= target && running > 0) return double(b) / double(s.histogram.size() - 1);
  }
  return 1.0;
}

BrickGrid brick_maxima(const Volume& v, unsigned brick_size) {
  BrickGrid grid = empty_grid(v, brick_size);
  VolumeStats scratch;
  scratch.histogram.assign(histogram_bins, 0);
  if (v.storage == ValueType::UInt16) scan(v, v.data16, 8, 65535, scratch, grid);
  else scan(v, v.data8, 0, 255, scratch, grid);
  return grid;
}

std::string content_hash(const Volume& v) {
  static_assert(std::endian::native == std::endian::little, "content_hash hashes the in-memory little-endian words");
  std::string head = "volperf-volume\n" + std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                     std::to_string(v.dims[2]) + "\n" + to_string(v.source_type) + "\n" + to_string(v.storage) + "\n";
  std::uint64_t h = util::fnv1a64(head);
  if (v.storage == ValueType::UInt8)
    h = util::fnv1a64({reinterpret_cast<const char*>(v.data8.data()), v.data8.size()}, h);
  else
    h = util::fnv1a64({reinterpret_cast<const char*>(v.data16.data()), v.data16.size() * 2}, h);
  return util::hex64(h);
}

}  // namespace volperf::volume
