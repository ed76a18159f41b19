#pragma once
// The measured work of collected volumes (schema 9's volume_work view), for the models' work features.
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "store/database.hpp"

namespace volperf::store {

struct VolumeWork {  // NaN where no collected configuration of the volume has the counter
  double rays, samples, bricks_visited, bricks_skipped, working_set_bytes;
};

// Per volume id: the mean over 'collect' runs (complete or partial) of each run's mean work over its
// sequence. With `image_pixels`, the per-ray amounts (rays, samples, bricks) of a run are scaled to that
// many pixels (t x pixels / run pixels, as load_dataset scales times; a run without "image" in its
// parameters is taken at `default_pixels`); the working set is not scaled.
std::map<std::int64_t, VolumeWork> collected_volume_work(const Database& db, std::optional<double> image_pixels,
                                                         double default_pixels);

// One rendered configuration: its counted (or, for a requested volume, estimated) work and its median time
// on the run's device. The models' frame type too (model::FrameWork); NaN where not known.
struct FrameWork {
  static constexpr double unknown = std::numeric_limits<double>::quiet_NaN();
  double rays = unknown, samples = unknown, bricks_visited = unknown, working_set_bytes = unknown;
  double voxels_per_pixel = unknown;  // core/footprint.hpp, from the configuration and the volume's grid
  double pixels = unknown;            // the configuration's image
  double ms = unknown;                // unknown for work that was estimated, not timed
  int seq = -1;                       // the configuration's position in its run's sequence (-1: estimated)
};

struct CollectedFrames {
  std::int64_t device_id, volume_id, run_id;
  std::vector<FrameWork> frames;  // in sequence order
};

// Every 'ok' configuration of every 'collect' run (complete or partial) that counted rays and samples,
// grouped by run and volume, ordered by volume, device, run.
std::vector<CollectedFrames> collected_frame_work(const Database& db);

// The kernel layouts (kernel_variant/volume_path, schema 12, then /tf_path from schema 14) each device's
// collected volumes were timed with: per device name, per layout ("packet/pairs/segments", or
// "packet/pairs" before schema 14) the number of volumes. The start-up probe chooses per volume, so one
// device's volumes may differ, and a device collected before and after schema 14 shows both forms (its
// older timings read the table); results before schema 12 record none and are left out.
std::map<std::string, std::map<std::string, int>> collected_layouts(const Database& db);

}  // namespace volperf::store
