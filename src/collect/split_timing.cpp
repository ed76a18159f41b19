#include "collect/split_timing.hpp"

#include <algorithm>

#include "render/split_series.hpp"

namespace volperf::collect {

SplitTimer::SplitTimer(render::Renderer& whole, const volume::Volume& volume, int parts,
                       const std::vector<scene::RenderConfig>& sequence)
    : whole_(whole), volume_(volume), parts_(parts) {
  for (const auto& c : sequence) margins_[c.downsample] = std::max(margins_[c.downsample], render::ghost_margin(c));
}

SplitTimer::~SplitTimer() = default;

store::SplitResult SplitTimer::time(const scene::RenderConfig& config, int frames) {
  auto& split = splits_[config.downsample];
  if (!split)
    split = std::make_unique<render::SplitRenderer>(whole_.session(), volume_, parts_, config,
                                                    std::max(margins_[config.downsample], render::ghost_margin(config)),
                                                    &whole_);
  const render::SplitSeries s = render::run_split_series(*split, config, {.frames = frames, .warmup = 1});
  const render::SplitSummary sum = render::summarize(*split, s);
  store::SplitResult r;
  r.parts = sum.parts;
  r.ghost_margin = int(sum.ghost_margin);
  r.n = frames;
  r.composite_ms = sum.composite_ms;
  r.slowest_part = sum.slowest_part;
  r.slowest_ms = sum.slowest_ms;
  r.mean_part_ms = sum.mean_part_ms;
  r.frame_ms = sum.frame_ms;
  r.image_rmse = render::rmse_rgb(s.first.image, whole_.render(config).image);
  for (const render::PartSummary& p : sum.part) {
    store::SplitPartRow row;
    row.part = p.index;
    for (int a = 0; a < 3; ++a) row.lo[std::size_t(a)] = p.lo[std::size_t(a)], row.hi[std::size_t(a)] = p.hi[std::size_t(a)];
    row.voxels = std::int64_t(p.voxels);
    row.bytes = std::int64_t(p.bytes);
    row.kernel_ms = p.kernel_ms;
    row.rays = p.rays;
    row.samples = p.samples;
    row.bricks_visited = p.bricks_visited;
    row.working_set_bytes = p.working_set_bytes;
    r.part.push_back(row);
  }
  return r;
}

}  // namespace volperf::collect
