#pragma once
// The work a scene asks of the ray caster, estimated on the CPU without a device: rays cast, samples taken
// (after early ray termination and empty-space skipping), bricks visited and skipped, and the bytes of the
// bricks the rays take samples in (the working set). The same quantities the kernel counts
// (render::FrameCounters), so a model fitted on counted work can predict from estimated work.
#include <cstdint>
#include <vector>

#include "scene/config.hpp"
#include "volume/volume.hpp"

namespace volperf::scene {

struct Work {
  double rays = 0;               // rays that meet the volume's box
  double samples = 0;            // volume samples taken
  double bricks_visited = 0;     // brick-DDA steps, summed over rays (0 without empty-space skipping)
  double bricks_skipped = 0;     // of those, invisible bricks
  double working_set_bytes = 0;  // bytes of the bricks any ray takes samples in
  double voxels_per_pixel = 0;   // the sampling density (core/footprint.hpp)
  double pixels = 0;             // the image
};

// Probe rays along the larger image side. 64 keeps the sample estimate within a few per cent of the kernel's
// count on the real volumes (tests/bench/work_estimate.sh) for about 1 ms per frame.
inline constexpr int work_probe_resolution = 64;

struct WorkEstimate {
  Work work;                // mean over the frames
  std::vector<Work> per_frame;  // each frame's, in order (what a model fitted per frame predicts from)
  double estimate_ms = 0;      // wall time of the estimate (brick grid, histograms and the walks)
  double estimate_cpu_ms = 0;  // its CPU time: on a loaded host the part that does not depend on the others' load
  std::size_t frames = 0;
  // Set when the estimate walked bricks coarser than the frames' (a volume of more than max_summary_bricks
  // bricks, scene/brick_summary.hpp): samples and working set then come from the coarser visibility, and
  // the brick steps are scaled by the edge ratio; 0 when it walked the frames' own bricks.
  int summary_brick_size = 0;
};

// The mean work of rendering `frames` of `volume` (the source volume; a configuration's down-sampling is
// applied here as the renderer applies it). Throws std::invalid_argument for an invalid configuration.
WorkEstimate estimate_work(const volume::Volume& volume, const std::vector<RenderConfig>& frames,
                           int resolution = work_probe_resolution);

struct BrickSummary;

// The same from a volume's brick summary (scene/brick_summary.hpp), without its voxels: equal to the estimate
// from the volume when the summary is on the frames' bricks. Throws std::invalid_argument for a down-sampled
// frame or one whose brick size does not divide the summary's.
WorkEstimate estimate_work(const BrickSummary& summary, const std::vector<RenderConfig>& frames,
                           int resolution = work_probe_resolution);

}  // namespace volperf::scene
