#include "scene/brick_summary.hpp"

#include <algorithm>
#include <limits>

namespace volperf::scene {

int summary_brick_size(const std::array<std::uint32_t, 3>& dims, int brick_size) {
  int b = std::max(1, brick_size);
  for (;;) {
    std::uint64_t bricks = 1;
    for (std::uint32_t n : dims) bricks *= (std::max<std::uint32_t>(n, 1) - 1) / std::uint32_t(b) + 1;
    if (bricks <= max_summary_bricks || b >= 1024) return b;
    b *= 2;
  }
}

BrickSummaryBuilder::BrickSummaryBuilder(const std::array<std::uint32_t, 3>& dims, const std::array<double, 3>& spacing,
                                         volume::ValueType storage, int brick_size, bool histograms, bool ranges)
    : ranges_(ranges) {
  s_.dims = dims;
  s_.spacing = spacing;
  s_.storage = storage;
  BrickGrid& g = s_.grid;
  g.brick_size = brick_size;
  g.volume_dims = dims;
  for (int a = 0; a < 3; ++a) g.dims[a] = (dims[a] - 1) / std::uint32_t(brick_size) + 1;
  if (ranges) {
    lo_.assign(g.count(), std::numeric_limits<std::uint16_t>::max());
    hi_.assign(g.count(), 0);
    for (int k = 0; k < 2; ++k) col_lo_[k].resize(dims[0]), col_hi_[k].resize(dims[0]);
  }
  if (!histograms) return;
  s_.histograms.assign(g.count() * brick_histogram_bins, 0);
  s_.voxels.assign(g.count(), 0);
  stride_ = std::uint64_t(dims[0]) * dims[1] * dims[2] > (std::uint64_t(1) << 22) ? 2 : 1;
  // Bins are 16-bit: a brick counts B voxels of each of at most ceil(B / stride)^2 rows, so bricks of more
  // than 40 voxels a side count rows and slices further apart, until that fits.
  const std::uint64_t B = std::uint64_t(brick_size);
  while (B * ((B + stride_ - 1) / stride_) * ((B + stride_ - 1) / stride_) > std::numeric_limits<std::uint16_t>::max())
    ++stride_;
  // Histogram bin of every stored value, as int(normalised value x bins): a table lookup per voxel instead of
  // a float multiply.
  const double max_value = storage == volume::ValueType::UInt8 ? 255.0 : 65535.0;
  bins_.resize(std::size_t(max_value) + 1);
  const float scale = float(1.0 / max_value);
  const double bins_per_unit = brick_histogram_bins * (1.0 - 1e-9);
  for (std::size_t v = 0; v < bins_.size(); ++v) bins_[v] = std::uint8_t(int(float(v) * scale * bins_per_unit));
}

namespace {

// lo/hi = the elementwise min/max of themselves and a row (loops the compiler vectorises at -O3).
template <class T>
void widen_columns(const T* row, std::uint32_t nx, std::uint16_t* lo, std::uint16_t* hi) {
  for (std::uint32_t x = 0; x < nx; ++x) {
    lo[x] = std::min<std::uint16_t>(lo[x], row[x]);
    hi[x] = std::max<std::uint16_t>(hi[x], row[x]);
  }
}

}  // namespace

// Brick row `by` of slice z is complete in its column slot: each brick's span of columns (its own B and the
// apron column, the next brick's first) reduced once, and merged into the bricks slice z belongs to.
void BrickSummaryBuilder::flush_brick_row(std::uint32_t by, std::uint32_t z) {
  const BrickGrid& g = s_.grid;
  const std::uint32_t B = std::uint32_t(g.brick_size), nx = s_.dims[0];
  const std::uint16_t* lo = col_lo_[by & 1].data();
  const std::uint16_t* hi = col_hi_[by & 1].data();
  const std::uint32_t bz1 = std::min(z / B, g.dims[2] - 1), bz0 = (z % B == 0 && z > 0) ? z / B - 1 : bz1;
  for (std::uint32_t bx = 0; bx < g.dims[0]; ++bx) {
    const std::uint32_t x0 = bx * B, x1 = std::min(x0 + B, nx - 1);
    std::uint16_t mn = lo[x0], mx = hi[x0];
    for (std::uint32_t x = x0 + 1; x <= x1; ++x) mn = std::min(mn, lo[x]), mx = std::max(mx, hi[x]);
    for (std::uint32_t bz = bz0; bz <= bz1; ++bz) {
      const std::size_t i = g.index(bx, by, bz);
      lo_[i] = std::min(lo_[i], mn);
      hi_[i] = std::max(hi_[i], mx);
    }
  }
}

template <class T>
void BrickSummaryBuilder::add_rows(const volume::Slab& slab, const T* data) {
  const BrickGrid& g = s_.grid;
  const std::uint32_t B = std::uint32_t(g.brick_size), nx = s_.dims[0];
  // Brick b along an axis reads voxels B*b .. min(B*(b + 1), n - 1): its own and one voxel of apron on the
  // high side (the next brick's first). Within a slice, the rows of a brick row (and its apron row, the
  // next brick row's first) are reduced column by column in a slot, and the slot is reduced across each
  // brick's columns once, when the brick row is complete (flush_brick_row): per row that is a vectorised
  // min and max, not a reduction per brick.
  for (std::uint64_t r = 0; r < slab.rows; ++r) {
    const std::uint64_t row_index = slab.first_row + r;
    const std::uint32_t y = slab.y_of(row_index), z = slab.z_of(row_index);
    const T* row = data + r * slab.row_length;
    const std::uint32_t by = std::min(y / B, g.dims[1] - 1);
    if (ranges_) {
      if (y % B == 0) {  // the first row of brick row `by`
        std::fill(col_lo_[by & 1].begin(), col_lo_[by & 1].end(), std::numeric_limits<std::uint16_t>::max());
        std::fill(col_hi_[by & 1].begin(), col_hi_[by & 1].end(), 0);
      }
      widen_columns(row, nx, col_lo_[by & 1].data(), col_hi_[by & 1].data());
      if (y % B == 0 && y > 0) {  // the apron row of the brick row before, which is complete with it
        widen_columns(row, nx, col_lo_[(by - 1) & 1].data(), col_hi_[(by - 1) & 1].data());
        flush_brick_row(by - 1, z);
      }
      if (y + 1 == s_.dims[1]) flush_brick_row(by, z);
    }
    if (bins_.empty() || z % stride_ != 0 || y % stride_ != 0) continue;
    const std::size_t row_brick = g.index(0, std::min(y / B, g.dims[1] - 1), std::min(z / B, g.dims[2] - 1));
    for (std::uint32_t bx = 0; bx < g.dims[0]; ++bx) {
      std::uint16_t* h = &s_.histograms[(row_brick + bx) * brick_histogram_bins];
      const std::uint32_t x1 = bx + 1 == g.dims[0] ? nx : (bx + 1) * B;
      for (std::uint32_t x = bx * B; x < x1; ++x) ++h[bins_[row[x]]];
      s_.voxels[row_brick + bx] += x1 - bx * B;
    }
  }
}

void BrickSummaryBuilder::add(const volume::Slab& slab) {
  if (slab.storage == volume::ValueType::UInt8) add_rows(slab, slab.data8);
  else add_rows(slab, slab.data16);
}

BrickSummary BrickSummaryBuilder::finish() {
  BrickGrid& g = s_.grid;
  if (!ranges_) return std::move(s_);
  const double scale = s_.storage == volume::ValueType::UInt8 ? 1.0 / 255.0 : 1.0 / 65535.0;
  g.min.resize(g.count());
  g.max.resize(g.count());
  for (std::size_t i = 0; i < g.count(); ++i) {
    g.min[i] = float(lo_[i] * scale);
    g.max[i] = float(hi_[i] * scale);
  }
  std::vector<std::uint16_t>().swap(lo_);
  std::vector<std::uint16_t>().swap(hi_);
  return std::move(s_);
}

BrickSummary summarize_bricks(const volume::Volume& v, int brick_size, bool histograms, bool ranges) {
  BrickSummaryBuilder b(v.dims, v.spacing, v.storage, brick_size, histograms, ranges);
  b.add(volume::whole_volume(v));
  return b.finish();
}

}  // namespace volperf::scene
