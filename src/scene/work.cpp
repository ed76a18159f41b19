#include "scene/work.hpp"

#include <chrono>
#include <ctime>
#include <map>
#include <memory>
#include <stdexcept>

#include "core/footprint.hpp"
#include "scene/bricks.hpp"
#include "scene/downsample.hpp"
#include "scene/work_probe.hpp"
#include "scene/work_split.hpp"

namespace volperf::scene {
namespace {

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

// What the estimate keeps per rendered level and brick size, built on first use.
struct Level {
  std::unique_ptr<volume::Volume> owned;
  const volume::Volume* volume = nullptr;
  std::map<int, std::unique_ptr<BrickGrid>> grids;
  std::map<int, std::unique_ptr<WorkProbe>> probes;
};

}  // namespace

WorkEstimate estimate_work(const volume::Volume& source, const std::vector<RenderConfig>& frames, int resolution) {
  return estimate_placed_work(source, frames, nullptr, resolution);
}

WorkEstimate estimate_placed_work(const volume::Volume& source, const std::vector<RenderConfig>& frames,
                                  const PartPlacement* placement, int resolution) {
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_ms();
  WorkEstimate out;
  std::map<int, Level> levels;
  std::map<std::string, std::vector<std::uint8_t>> visibility;
  std::vector<std::uint8_t> touched;
  const int voxel_bytes = int(volume::storage_bytes_per_voxel(source.storage));
  for (const RenderConfig& c : frames) {
    validate(c);
    Level& lv = levels[c.downsample];
    if (!lv.volume) {
      if (c.downsample > 1) lv.owned = std::make_unique<volume::Volume>(downsample(source, c.downsample));
      lv.volume = lv.owned ? lv.owned.get() : &source;
    }
    auto& grid = lv.grids[c.brick_size];
    if (!grid) grid = std::make_unique<BrickGrid>(build_brick_grid(*lv.volume, c.brick_size));
    auto& probe = lv.probes[c.brick_size];
    if (!probe) {
      probe = std::make_unique<WorkProbe>(*lv.volume, *grid, resolution);
      if (placement) {
        // A part is cut from the rendered level: a down-sampled level would need its own split.
        if (c.downsample > 1) throw std::invalid_argument("the work of a split part needs frames without down-sampling");
        probe->place(placement->whole_dims, placement->offset);
      }
    }
    // Without empty-space skipping the kernel samples every brick and walks none.
    const std::string key = c.ess ? visibility_key(c) : "all";
    auto vis = visibility.find(key);
    if (vis == visibility.end())
      vis = visibility.emplace(key, c.ess ? brick_visibility(*grid, c) : std::vector<std::uint8_t>(grid->count(), 1)).first;
    const ProbeTotals t = probe->trace(c, vis->second, &touched);
    const double per_ray = double(c.width) * c.height / double(t.rays);
    Work f;
    f.rays = double(t.box_hits) * per_ray;
    f.samples = t.samples * per_ray;
    if (c.ess) {
      f.bricks_visited = t.bricks_visited * per_ray;
      f.bricks_skipped = t.bricks_skipped * per_ray;
    }
    f.working_set_bytes = double(working_set_bytes(*grid, touched, voxel_bytes));
    // A part is seen through the whole volume's camera: the whole volume's sampling density.
    const auto& dims = placement ? placement->whole_dims : source.dims;
    f.voxels_per_pixel = voxels_per_pixel({dims[0], dims[1], dims[2]}, source.spacing, c.fov_y_deg,
                                          c.distance, c.height, c.downsample);
    f.pixels = double(c.width) * c.height;
    out.per_frame.push_back(f);
    ++out.frames;
  }
  if (out.frames) {
    const double n = double(out.frames);
    for (const Work& f : out.per_frame) {
      out.work.rays += f.rays / n, out.work.samples += f.samples / n;
      out.work.bricks_visited += f.bricks_visited / n, out.work.bricks_skipped += f.bricks_skipped / n;
      out.work.working_set_bytes += f.working_set_bytes / n;
      out.work.voxels_per_pixel += f.voxels_per_pixel / n, out.work.pixels += f.pixels / n;
    }
  }
  out.estimate_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  out.estimate_cpu_ms = thread_cpu_ms() - cpu_start;
  return out;
}

}  // namespace volperf::scene
