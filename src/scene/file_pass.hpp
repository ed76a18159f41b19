#pragma once
// One pass over a volume file for everything the planner and `volumes inspect` need of it, in bounded
// memory (a few slabs and the brick summary, never the voxels): the descriptor and value range, the
// statistics, the content hash, and the brick summary the work estimate walks (scene/brick_summary.hpp).
// The content hash (FNV-1a, one byte after the other) runs on a thread of its own beside the reading and
// the rest, so a pass costs about what the hash costs.
#include <optional>
#include <string>

#include "scene/brick_summary.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

namespace volperf::scene {

struct FilePassOptions {
  double noise_threshold = volume::default_noise_threshold;
  unsigned stats_brick_size = volume::default_brick_size;  // the statistics' brick occupancy
  int work_brick_size = 16;  // the frames' brick size: the summary is on summary_brick_size(dims, it)
  bool bricks = true;        // false: no brick summary (statistics and hash only)
  std::uint64_t slab_bytes = volume::default_slab_bytes;
};

struct FilePass {
  volume::Volume volume;  // the descriptor, value range and disk bytes; no voxels
  volume::VolumeStats stats;
  std::string content_hash;
  BrickSummary bricks;    // empty when options.bricks is false
  double seconds = 0;     // wall time of the pass
};

// Reads `header` once (volume::read_header checked it). Throws Error(Input) for bad data, as volume::load.
FilePass pass_file(const volume::Header& header, const FilePassOptions& options = {});

}  // namespace volperf::scene
