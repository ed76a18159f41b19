#pragma once
// The empty frame: a configuration rendered through a part view whose clip region is empty
// (render::empty_part_view), so every ray is set up and every pixel written, but none samples. Its time is
// what a split part costs beyond its work (plan/split_step.cpp): each whole-volume frame pays it once,
// together with its work, so the work model fitted on them cannot separate it. Measured once per collect
// run, at the run's image, and stored as store::empty_frame_metric.
#include <cstdint>
#include <string>

#include "bench/bench.hpp"
#include "collect/timing.hpp"
#include "store/measurements.hpp"

namespace volperf::collect {

// Warm-up frames (the first builds the split kernel), then frames until both `budget_ms` and `min_reps`
// (at least 10) are reached, then one counted frame that must show no sample. An OpenCL or runtime error,
// an invalid image or a sample makes a result with status "failed" and its reason: the collection goes
// on. Stored like a micro-benchmark's result (bench::store_result), in ms.
bench::BenchResult time_empty_frame(render::Renderer& renderer, const scene::RenderConfig& config,
                                    const TimingOptions& options);

// Times and stores the run's empty frame unless the run has one (it is measured once per run, with the
// first volume the collector times), and logs it.
void store_empty_frame_once(const store::Database& db, std::int64_t run_id, std::int64_t device_id,
                            const std::string& device_name, render::Renderer& renderer,
                            const scene::RenderConfig& config, const TimingOptions& options);

}  // namespace volperf::collect
