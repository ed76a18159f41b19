#include "collect/empty_frame.hpp"

#include <algorithm>
#include <cstdio>

#include "core/log.hpp"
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
  const render::RenderOptions through{.part = &view};
  // At least 10 frames even where the configurations take fewer: one figure stands for every part.
  const int min_reps = std::max(o.min_reps, 10), max_reps = std::max(o.max_reps, min_reps);
  ConfigTiming t;
  warm_up(renderer, config, std::max(1, o.warmup), t, through);
  time_slice(renderer, config, o.budget_ms, min_reps, max_reps, t, through);
  guarded(t, [&] {
    const auto counted = renderer.render(config, {.counters = true, .part = &view});
    if (counted.counters && counted.counters->samples == 0) return;
    t.ok = false;
    t.reason = "it took " + std::to_string(counted.counters ? counted.counters->samples : 0) + " samples (expected none)";
  });
  if (!t.ok) {
    row.reason = "empty frame: " + t.reason;
    return row;
  }
  bench::set_ok(row, std::move(t.samples_ms));
  return row;
}

void store_empty_frame_once(const store::Database& db, std::int64_t run_id, std::int64_t device_id,
                            const std::string& device_name, render::Renderer& renderer,
                            const scene::RenderConfig& config, const TimingOptions& options) {
  if (store::has_measurement(db, run_id, store::empty_frame_metric)) return;
  const bench::BenchResult empty = time_empty_frame(renderer, config, options);
  bench::store_result(db, run_id, device_id, empty);
  if (!empty.value) {
    log::warn(device_name + ": empty frame not measured: " + empty.reason);
    return;
  }
  char ms[32];
  std::snprintf(ms, sizeof ms, "%.3f", *empty.value);
  log::info(device_name + ": empty frame " + ms + " ms (launch and whole-image pass, no sample)");
}

}  // namespace volperf::collect
