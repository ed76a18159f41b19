#pragma once
// What `volperf plan --volume FILE` needs of a file: its descriptor, content hash (matched against the
// collected volumes), statistics and the work estimate over the planner's frames. From the pass cache
// (store/volume_pass.hpp) when the file is unchanged since the pass that read it (the header's and the data
// file's device, inode, size and times), else from one pass over it in bounded memory (scene::pass_file),
// stored for the next call where the database is writable. What is cached, by content hash:
//   - the content hash and statistics of a file (no voxel is read on a hit);
//   - the brick summary the work estimate walks, so other frames or a new build estimate without a pass;
//   - the work estimate under a key of the frames, the estimator's format and this build.
#include <string>
#include <vector>

#include "scene/config.hpp"
#include "scene/work.hpp"
#include "store/database.hpp"
#include "volume/stats.hpp"
#include "volume/volume.hpp"

namespace volperf::plan {

struct VolumeFile {
  volume::Volume volume;  // the descriptor and value range (no voxels)
  std::string content_hash;
  volume::VolumeStats stats;  // at the default noise threshold and brick size
  scene::WorkEstimate work;   // over the caller's frames (empty without frames)
  bool pass_cached = false;     // hash and statistics from the cache: the file was not read
  bool summary_cached = false;  // the work was estimated from a cached brick summary
  bool work_cached = false;     // the work estimate itself from the cache
  double pass_seconds = 0;      // the pass over the voxels, now or when it was cached
  double lookup_ms = 0;         // wall time of this call
  std::string note;             // why nothing was stored (a database not writable here), or ""
};

// Throws Error(Input) for a bad file, as volume::load does; a damaged or foreign cache entry is a miss.
VolumeFile read_volume_file(const store::Database& db, bool writable, const std::string& path,
                            const std::vector<scene::RenderConfig>& frames);

// The key of a work estimate over `frames` (their configurations, the probe resolution, the estimator's
// format and this build).
std::string work_key(const std::vector<scene::RenderConfig>& frames, int resolution);

}  // namespace volperf::plan
