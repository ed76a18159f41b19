#include "volume/stats.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/util.hpp"
#include "volume/slabs.hpp"

namespace volperf::volume {

namespace {

void check_options(double noise_threshold, unsigned brick_size) {
  if (!(noise_threshold >= 0 && noise_threshold < 1))
    fail_usage("noise threshold must be in [0, 1), not " + std::to_string(noise_threshold));
  if (brick_size < 1 || brick_size > 1024) fail_usage("brick size must be 1..1024, not " + std::to_string(brick_size));
}

// One row: histogram, count above the cut, sum, and the column maxima of its brick row. Four interleaved
// sub-histograms, so a run of equal values (the empty space of most volumes) does not wait on one counter.
template <class T>
void scan_row(const T* row, std::uint32_t nx, unsigned shift, std::uint64_t cut, std::uint16_t* column_max,
              std::array<std::array<std::uint32_t, histogram_bins>, 4>& h, std::uint64_t& above, std::uint64_t& sum) {
  std::uint32_t x = 0;
  for (; x + 4 <= nx; x += 4) {
    ++h[0][row[x] >> shift], ++h[1][row[x + 1] >> shift], ++h[2][row[x + 2] >> shift], ++h[3][row[x + 3] >> shift];
  }
  for (; x < nx; ++x) ++h[0][row[x] >> shift];
  // Vectorised at -O3: the counts in 32 bits per row (a row has at most 65536 values).
  std::uint32_t n_above = 0;
  std::uint64_t row_sum = 0;
  const T cut_value = T(std::min<std::uint64_t>(cut, std::numeric_limits<T>::max()));
  for (x = 0; x < nx; ++x) {
    n_above += row[x] > cut_value;
    row_sum += row[x];
    column_max[x] = std::max<std::uint16_t>(column_max[x], row[x]);
  }
  above += n_above;
  sum += row_sum;
}

}  // namespace

StatsAccumulator::StatsAccumulator(const std::array<std::uint32_t, 3>& dims, ValueType storage, double noise_threshold,
                                   unsigned brick_size)
    : dims_(dims), storage_(storage) {
  check_options(noise_threshold, brick_size);
  s_.noise_threshold = noise_threshold;
  s_.brick_size = brick_size;
  s_.histogram.assign(histogram_bins, 0);
  // value / max > threshold  <=>  value > floor(threshold * max) for integer values.
  cut_ = std::uint64_t(std::floor(noise_threshold * (storage == ValueType::UInt16 ? 65535.0 : 255.0)));
  for (int a = 0; a < 3; ++a) grid_[a] = (dims[a] + brick_size - 1) / brick_size;
  brick_max_.assign(std::uint64_t(grid_[0]) * grid_[1] * grid_[2], 0);
  column_max_.assign(dims[0], 0);
}

void StatsAccumulator::add(const Slab& slab) {
  std::array<std::array<std::uint32_t, histogram_bins>, 4> h{};
  std::uint64_t since_flush = 0;
  const unsigned bs = s_.brick_size;
  auto flush = [&] {
    for (auto& part : h)
      for (unsigned b = 0; b < histogram_bins; ++b) s_.histogram[b] += part[b], part[b] = 0;
    since_flush = 0;
  };
  const std::uint32_t nx = dims_[0];
  for (std::uint64_t r = 0; r < slab.rows; ++r) {
    const std::uint64_t row = slab.first_row + r;
    const std::uint32_t y = slab.y_of(row), z = slab.z_of(row);
    if (y % bs == 0) std::fill(column_max_.begin(), column_max_.end(), 0);
    const std::uint64_t at = r * slab.row_length;
    if (storage_ == ValueType::UInt16)
      scan_row(slab.data16 + at, nx, 8, cut_, column_max_.data(), h, s_.voxels_above, sum_);
    else
      scan_row(slab.data8 + at, nx, 0, cut_, column_max_.data(), h, s_.voxels_above, sum_);
    // The brick row is complete: its bricks' maxima from the column maxima, once per brick row.
    if (y % bs == bs - 1 || y + 1 == dims_[1]) {
      std::uint16_t* bricks = brick_max_.data() + (std::uint64_t(z / bs) * grid_[1] + y / bs) * grid_[0];
      for (std::uint32_t b = 0, x0 = 0; x0 < nx; ++b, x0 += bs) {
        std::uint16_t m = 0;
        for (std::uint32_t x = x0; x < std::min(nx, x0 + bs); ++x) m = std::max(m, column_max_[x]);
        bricks[b] = std::max(bricks[b], m);
      }
    }
    // Sub-histogram counters are 32-bit: flushed long before 2^32 values.
    if ((since_flush += slab.row_length) > (1u << 30)) flush();
  }
  flush();
}

VolumeStats StatsAccumulator::finish() const {
  VolumeStats s = s_;
  const std::uint64_t voxels = std::uint64_t(dims_[0]) * dims_[1] * dims_[2];
  s.mean = voxels ? double(sum_) / double(voxels) / (storage_ == ValueType::UInt16 ? 65535.0 : 255.0) : 0.0;
  s.bricks = grid_;
  s.bricks_total = brick_max_.size();
  s.bricks_occupied = 0;
  for (std::uint16_t m : brick_max_) s.bricks_occupied += m > cut_;
  s.fill_fraction = voxels ? double(s.voxels_above) / double(voxels) : 0.0;
  s.brick_occupancy = s.bricks_total ? double(s.bricks_occupied) / double(s.bricks_total) : 0.0;
  return s;
}

VolumeStats compute_stats(const Volume& v, double noise_threshold, unsigned brick_size) {
  StatsAccumulator acc(v.dims, v.storage, noise_threshold, brick_size);
  acc.add(whole_volume(v));
  return acc.finish();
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
  StatsAccumulator acc(v.dims, v.storage, 0.0, brick_size);
  acc.add(whole_volume(v));
  const VolumeStats s = acc.finish();
  return {s.bricks, brick_size, acc.brick_max()};
}

ContentHasher::ContentHasher(const std::array<std::uint32_t, 3>& dims, ValueType source_type, ValueType storage) {
  const std::string head = "volperf-volume\n" + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                           std::to_string(dims[2]) + "\n" + to_string(source_type) + "\n" + to_string(storage) + "\n";
  h_ = util::fnv1a64(head);
}

void ContentHasher::add(const Slab& slab) {
  static_assert(std::endian::native == std::endian::little, "content_hash hashes the in-memory little-endian words");
  if (slab.storage == ValueType::UInt8)
    h_ = util::fnv1a64({reinterpret_cast<const char*>(slab.data8), slab.values()}, h_);
  else
    h_ = util::fnv1a64({reinterpret_cast<const char*>(slab.data16), slab.values() * 2}, h_);
}

std::string ContentHasher::finish() const { return util::hex64(h_); }

std::string content_hash(const Volume& v) {
  ContentHasher hasher(v.dims, v.source_type, v.storage);
  hasher.add(whole_volume(v));
  return hasher.finish();
}

}  // namespace volperf::volume
