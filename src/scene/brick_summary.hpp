#pragma once
// What the CPU work estimate needs of a volume, without its voxels: the brick grid (each brick's value range,
// with the apron trilinear sampling reads) and each brick's value histogram. Built from a volume's slabs in
// one pass (volume/slabs.hpp), so the work of a file larger than memory can be estimated, or from a volume
// in memory through the same builder, so both give the same numbers.
#include <array>
#include <cstdint>
#include <vector>

#include "scene/bricks.hpp"
#include "volume/slabs.hpp"
#include "volume/volume.hpp"

namespace volperf::scene {

// Bins of a brick's value histogram (the per-sample opacity of a brick is its histogram weighted by the
// transfer function, WorkProbe::prepare).
inline constexpr int brick_histogram_bins = 32;

// The most bricks a summary holds: 2^21 bricks of 16 voxels are 8.6 G voxels (2048^3); a larger volume is
// summarised on bricks of twice the edge (see summary_brick_size), so its summary stays near 200 MB.
inline constexpr std::uint64_t max_summary_bricks = std::uint64_t(1) << 21;

struct BrickSummary {
  std::array<std::uint32_t, 3> dims{0, 0, 0};
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  volume::ValueType storage = volume::ValueType::UInt8;
  BrickGrid grid;
  // brick_histogram_bins counts per brick of the voxels that partition the volume into bricks (no apron;
  // the last brick along an axis takes the rest). Above 2^22 voxels only every other row and slice is
  // counted (a quarter of the voxels, still >= 1024 per full brick of 16), which estimates the opacity
  // as well at a quarter of the cost; bricks of more than 40 voxels a side count rows and slices further
  // apart, so a brick's counts fit its 16-bit bins (at most 65535 counted voxels).
  std::vector<std::uint16_t> histograms;
  std::vector<std::uint32_t> voxels;  // the counted voxels per brick (its histogram's total)

  std::uint64_t bytes() const { return grid.count() * (8 + 4) + histograms.size() * 2; }
};

// The brick edge a summary of a volume of `dims` is built on for a configuration's `brick_size`: the
// configuration's own, doubled until the grid has at most max_summary_bricks bricks.
int summary_brick_size(const std::array<std::uint32_t, 3>& dims, int brick_size);

class BrickSummaryBuilder {
 public:
  // histograms = false: the grid only (what the renderer's empty-space skipping needs); ranges = false: the
  // histograms only (for a caller that has the grid already), the grid's min and max left empty.
  BrickSummaryBuilder(const std::array<std::uint32_t, 3>& dims, const std::array<double, 3>& spacing,
                      volume::ValueType storage, int brick_size, bool histograms = true, bool ranges = true);
  // The volume's slabs in order.
  void add(const volume::Slab& slab);
  BrickSummary finish();

 private:
  template <class T>
  void add_rows(const volume::Slab& slab, const T* data);
  void flush_brick_row(std::uint32_t by, std::uint32_t z);

  BrickSummary s_;
  std::uint32_t stride_ = 1;
  std::vector<std::uint16_t> lo_, hi_;  // storage units
  std::array<std::vector<std::uint16_t>, 2> col_lo_, col_hi_;  // per column, brick rows by alternating
  std::vector<std::uint8_t> bins_;  // histogram bin per stored value
  bool ranges_ = true;
};

// The summary of a volume in memory (the same builder over the volume as one slab).
BrickSummary summarize_bricks(const volume::Volume& volume, int brick_size, bool histograms = true, bool ranges = true);

}  // namespace volperf::scene
