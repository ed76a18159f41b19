#include "frame/recompute.hpp"

#include <map>
#include <memory>
#include <utility>

#include "frame/features.hpp"
#include "scene/bricks.hpp"
#include "scene/downsample.hpp"

namespace volperf::frame {

void recompute_features(std::vector<FrameRecord>& frames, const volume::Volume& source, int probe_resolution,
                        const scene::GroupSchedule& schedule) {
  // One level, grid and probe per (down-sampling, brick size), as the renderer keeps them.
  struct Level {
    volume::Volume volume;
    scene::BrickGrid grid;
    std::unique_ptr<FeatureProbe> probe;
  };
  std::map<std::pair<int, int>, std::unique_ptr<Level>> levels;
  for (FrameRecord& f : frames) {
    const scene::RenderConfig& c = f.config;
    auto& level = levels[{c.downsample, c.brick_size}];
    if (!level) {
      level = std::make_unique<Level>();
      level->volume = c.downsample == 1 ? source : scene::downsample(source, c.downsample);
      level->grid = scene::build_brick_grid(level->volume, c.brick_size);
      level->probe = std::make_unique<FeatureProbe>(level->volume, level->grid, probe_resolution, schedule);
    }
    const ProbeResult p = level->probe->compute(c, scene::brick_visibility(level->grid, c));
    f.features = p.features;
    f.work = p.work;
  }
}

}  // namespace volperf::frame
