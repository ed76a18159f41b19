#include "scene/bricks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/util.hpp"
#include "scene/brick_summary.hpp"

namespace volperf::scene {

std::array<double, 6> BrickGrid::bounds(std::size_t i) const {
  const std::uint32_t b[3] = {std::uint32_t(i % dims[0]), std::uint32_t(i / dims[0] % dims[1]),
                              std::uint32_t(i / (std::size_t(dims[0]) * dims[1]))};
  std::array<double, 6> out;
  for (int a = 0; a < 3; ++a) {
    out[a] = double(b[a]) * brick_size;
    out[3 + a] = std::min(double(b[a] + 1) * brick_size, volume_dims[a] - 1.0);
  }
  return out;
}

std::uint64_t BrickGrid::voxels(std::size_t i) const {
  const std::uint32_t b[3] = {std::uint32_t(i % dims[0]), std::uint32_t(i / dims[0] % dims[1]),
                              std::uint32_t(i / (std::size_t(dims[0]) * dims[1]))};
  std::uint64_t n = 1;
  for (int a = 0; a < 3; ++a) {
    // The last brick along an axis takes every voxel beyond it (the grid has floor((n - 1) / B) + 1 bricks).
    const std::uint32_t lo = b[a] * brick_size, hi = b[a] + 1 == dims[a] ? volume_dims[a] : lo + brick_size;
    n *= hi - lo;
  }
  return n;
}

std::uint64_t working_set_bytes(const BrickGrid& grid, const std::vector<std::uint8_t>& touched, int bytes_per_voxel) {
  std::uint64_t voxels = 0;
  for (std::size_t i = 0; i < touched.size() && i < grid.count(); ++i)
    if (touched[i]) voxels += grid.voxels(i);
  return voxels * std::uint64_t(bytes_per_voxel);
}

BrickGrid build_brick_grid(const volume::Volume& v, int brick_size) {
  return summarize_bricks(v, brick_size, false).grid;
}

std::vector<std::uint8_t> brick_visibility(const BrickGrid& g, const RenderConfig& c) {
  std::vector<std::uint8_t> visible(g.count(), 0);
  const float threshold = float(c.noise_threshold);
  if (c.mode == Mode::Dvr) {
    const std::vector<float> table = c.tf.kernel_table(kernel_table_size, 1.0);
    const int last = kernel_table_size - 1;
    // Prefix count of entries with alpha > 0, so each brick's range query is O(1).
    std::vector<int> count(kernel_table_size + 1, 0);
    // A NaN entry counts as visible: broken input must reach the image (and be reported), not vanish.
    for (int i = 0; i < kernel_table_size; ++i) count[i + 1] = count[i] + (!(table[4 * i + 3] <= 0) ? 1 : 0);
    for (std::size_t b = 0; b < g.count(); ++b) {
      const float lo = std::max(g.min[b], threshold), hi = g.max[b];
      if (hi < lo) continue;
      // The kernel reads the entry nearest to the sample value, so these are the entries [lo, hi] reaches.
      const int i0 = std::clamp(int(lo * last + 0.5f), 0, last);
      const int i1 = std::clamp(int(hi * last + 0.5f), 0, last);
      visible[b] = count[i1 + 1] - count[i0] > 0;
    }
  } else if (c.mode == Mode::Iso) {
    for (std::size_t b = 0; b < g.count(); ++b) visible[b] = g.min[b] <= c.iso_value && c.iso_value <= g.max[b];
  } else {
    for (std::size_t b = 0; b < g.count(); ++b) visible[b] = g.max[b] > 0 && g.max[b] >= threshold;
  }
  return visible;
}

std::string visibility_key(const RenderConfig& c) {
  nlohmann::json j = {{"mode", to_string(c.mode)}, {"brick_size", c.brick_size}, {"downsample", c.downsample}};
  if (c.mode == Mode::Dvr) j["tf"] = c.tf.to_json()["points"];
  if (c.mode == Mode::Iso)
    j["iso_value"] = c.iso_value;
  else
    j["noise_threshold"] = c.noise_threshold;
  return util::hex64(util::fnv1a64(j.dump()));
}

}  // namespace volperf::scene
