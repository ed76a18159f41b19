#include "scene/work.hpp"

#include <chrono>
#include <ctime>
#include <map>
#include <memory>
#include <stdexcept>

#include "core/footprint.hpp"
#include "scene/brick_summary.hpp"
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

// One rendered level's summaries and probes per brick size, built on first use.
struct Level {
  std::unique_ptr<volume::Volume> owned;
  const volume::Volume* volume = nullptr;
  std::map<int, std::unique_ptr<BrickSummary>> summaries;
  std::map<int, std::unique_ptr<WorkProbe>> probes;
};

// Frame `c` through `probe` (on `summary`'s bricks, which may be coarser than the frame's: see WorkEstimate).
Work frame_work(const RenderConfig& c, const BrickSummary& summary, WorkProbe& probe,
                std::map<std::string, std::vector<std::uint8_t>>& visibility, std::vector<std::uint8_t>& touched,
                const std::array<std::uint32_t, 3>& camera_dims, const std::array<double, 3>& spacing) {
  const BrickGrid& grid = summary.grid;
  // Without empty-space skipping the kernel samples every brick and walks none.
  const std::string key = c.ess ? visibility_key(c) : "all";
  auto vis = visibility.find(key);
  if (vis == visibility.end())
    vis = visibility.emplace(key, c.ess ? brick_visibility(grid, c) : std::vector<std::uint8_t>(grid.count(), 1)).first;
  const ProbeTotals t = probe.trace(c, vis->second, &touched);
  const double per_ray = double(c.width) * c.height / double(t.rays);
  // A ray crosses about edge-ratio times as many of the frame's bricks as of the summary's.
  const double brick_ratio = double(grid.brick_size) / double(c.brick_size);
  Work f;
  f.rays = double(t.box_hits) * per_ray;
  f.samples = t.samples * per_ray;
  if (c.ess) {
    f.bricks_visited = t.bricks_visited * per_ray * brick_ratio;
    f.bricks_skipped = t.bricks_skipped * per_ray * brick_ratio;
  }
  f.working_set_bytes = double(working_set_bytes(grid, touched, int(volume::storage_bytes_per_voxel(summary.storage))));
  f.voxels_per_pixel = voxels_per_pixel({camera_dims[0], camera_dims[1], camera_dims[2]}, spacing, c.fov_y_deg,
                                        c.distance, c.height, c.downsample);
  f.pixels = double(c.width) * c.height;
  return f;
}

void finish(WorkEstimate& out, std::chrono::steady_clock::time_point start, double cpu_start) {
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
}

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
  for (const RenderConfig& c : frames) {
    validate(c);
    Level& lv = levels[c.downsample];
    if (!lv.volume) {
      if (c.downsample > 1) lv.owned = std::make_unique<volume::Volume>(downsample(source, c.downsample));
      lv.volume = lv.owned ? lv.owned.get() : &source;
    }
    auto& summary = lv.summaries[c.brick_size];
    if (!summary) summary = std::make_unique<BrickSummary>(summarize_bricks(*lv.volume, c.brick_size));
    auto& probe = lv.probes[c.brick_size];
    if (!probe) {
      probe = std::make_unique<WorkProbe>(*summary, resolution);
      if (placement) {
        // A part is cut from the rendered level: a down-sampled level would need its own split.
        if (c.downsample > 1) throw std::invalid_argument("the work of a split part needs frames without down-sampling");
        probe->place(placement->whole_dims, placement->offset);
      }
    }
    // A part is seen through the whole volume's camera: the whole volume's sampling density.
    const auto& dims = placement ? placement->whole_dims : source.dims;
    out.per_frame.push_back(frame_work(c, *summary, *probe, visibility, touched, dims, source.spacing));
    ++out.frames;
  }
  finish(out, start, cpu_start);
  return out;
}

WorkEstimate estimate_work(const BrickSummary& summary, const std::vector<RenderConfig>& frames, int resolution) {
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_ms();
  WorkEstimate out;
  std::map<std::string, std::vector<std::uint8_t>> visibility;
  std::vector<std::uint8_t> touched;
  WorkProbe probe(summary, resolution);
  for (const RenderConfig& c : frames) {
    validate(c);
    if (c.downsample != 1) throw std::invalid_argument("the work of a volume's summary needs frames without down-sampling");
    if (summary.grid.brick_size % c.brick_size != 0)
      throw std::invalid_argument("a summary on bricks of " + std::to_string(summary.grid.brick_size) +
                                  " cannot estimate frames with bricks of " + std::to_string(c.brick_size));
    out.per_frame.push_back(frame_work(c, summary, probe, visibility, touched, summary.dims, summary.spacing));
    ++out.frames;
  }
  if (!frames.empty() && summary.grid.brick_size != frames.front().brick_size) out.summary_brick_size = summary.grid.brick_size;
  finish(out, start, cpu_start);
  return out;
}

}  // namespace volperf::scene
