#include "collect/empty_frame.hpp"

#include <algorithm>
#include <chrono>

#include "core/error.hpp"
#include "device/opencl.hpp"
#include "render/split.hpp"

namespace volperf::collect {

bench::BenchResult time_empty_frame(render::Renderer& renderer, const scene::RenderConfig& config,
                                    const TimingOptions& o) {
  bench::BenchResult row;
  row.metric = store::empty_frame_metric;
  row.unit = "ms";
  row.timer = "device";
  row.status = "failed";
  const render::PartView view = render::empty_part_view(renderer.rendered_volume(config.downsample).dims);
  std::vector<double> ms;
  try {
    for (int i = 0; i < std::max(1, o.warmup); ++i) renderer.render(config, {.part = &view});
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    // At least 10 frames even where the configurations take fewer: one figure stands for every part.
    const int min_reps = std::max(o.min_reps, 10), max_reps = std::max(o.max_reps, min_reps);
    for (int n = 1;; ++n) {
      const auto frame = renderer.render(config, {.part = &view});
      if (!frame.valid) {
        row.reason = "invalid empty frame: " + frame.invalid_reason;
        return row;
      }
      ms.push_back(frame.kernel_ms);
      const double wall_ms = std::chrono::duration<double, std::milli>(clock::now() - start).count();
      if ((wall_ms >= o.budget_ms && n >= min_reps) || n >= max_reps) break;
    }
    const auto counted = renderer.render(config, {.counters = true, .part = &view});
    if (!counted.counters || counted.counters->samples != 0) {
      row.reason = "the empty frame took " + std::to_string(counted.counters ? counted.counters->samples : 0) +
                   " samples (expected none)";
      return row;
    }
  } catch (const cl::Error& e) {
    row.reason = std::string("OpenCL error in ") + e.what() + ": " + device::cl_error_name(e.err());
    return row;
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::Runtime) throw;
    row.reason = e.what();
    return row;
  }
  bench::set_ok(row, std::move(ms));
  return row;
}

}  // namespace volperf::collect
