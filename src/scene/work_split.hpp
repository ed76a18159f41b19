#pragma once
// The work of each part of a sort-last split (scene/split.hpp), estimated on the CPU without a device: each
// part is its own sub-volume (its own brick grid, empty-space skipping and ERT, its accumulated opacity 0
// at its entry) seen through the whole volume's camera and sampled at the whole ray's sample positions,
// as `volperf render --split` renders it. What the planner predicts each part's time from.
#include <array>
#include <cstdint>
#include <vector>

#include "scene/split.hpp"
#include "scene/work.hpp"

namespace volperf::scene {

// Where a sub-volume sits in the volume the camera frames.
struct PartPlacement {
  std::array<std::uint32_t, 3> whole_dims{0, 0, 0};
  std::array<std::uint32_t, 3> offset{0, 0, 0};  // the sub-volume's first voxel in the whole one
};

// estimate_work for `volume` rendered as a part placed in a whole volume (nullptr: the volume itself).
// Throws std::invalid_argument for a down-sampled frame of a placed part.
WorkEstimate estimate_placed_work(const volume::Volume& volume, const std::vector<RenderConfig>& frames,
                                  const PartPlacement* placement, int resolution = work_probe_resolution);

// The voxels lo..hi (inclusive) of `volume` as a volume of their own (same spacing and value type).
volume::Volume extract_part(const volume::Volume& volume, const SplitPart& part);

struct SplitWorkEstimate {
  std::vector<WorkEstimate> parts;  // by split.parts index: each part's work per frame and its mean
  double estimate_ms = 0;           // wall time of all of it, cutting the parts included
};

// The work of every part of `split` (a kd_split of volume.dims) over `frames`. One part (N = 1) is the
// whole volume and gives estimate_work's numbers exactly.
SplitWorkEstimate estimate_split_work(const volume::Volume& volume, const Split& split,
                                      const std::vector<RenderConfig>& frames, int resolution = work_probe_resolution);

}  // namespace volperf::scene
