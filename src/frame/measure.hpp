#pragma once
// Runs an interaction sequence: per configuration the features first (timed, before anything is rendered),
// then warm-up renders, then `repeats` kernel timings from OpenCL profiling events taken in rounds over
// the sequence(s), reported by their median.
#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include "frame/features.hpp"
#include "render/renderer.hpp"

namespace volperf::frame {

struct FrameRecord {
  int seq = 0;
  scene::RenderConfig config;
  FeatureVector features{};
  ProbeWork work;
  double feature_us = 0;  // per-frame pre-pass
  double tf_us = 0;       // per-brick opacity update, when this frame changed the transfer function (else 0)
  std::vector<double> kernel_ms;
  double median_ms = 0, mad_ms = 0, min_ms = 0;
  double ms = 0;  // the configuration's time the models see: median_ms, or min_ms (MeasureOptions::statistic)
  // Diagnostics from an untimed render with the kernel's counters (MeasureOptions::count only): what the
  // sample estimate is trying to predict. Never a model input: it exists only after the frame.
  std::optional<render::FrameCounters> counted;
  // The same render's samples as the packet kernel steps through them, idle lanes included
  // (Renderer::packet_samples; diagnostic; NaN without counters or on the scalar kernel).
  double counted_packet_samples = NAN;
  // The kernel's samples of the compute unit that finished last, times the units, with the work-groups
  // handed out as Renderer::group_schedule says (what est_samples_busiest estimates; diagnostic; NaN
  // without counters).
  double counted_samples_busiest = NAN;
};

struct MeasureOptions {
  int warmup = 1;   // untimed renders per configuration
  int repeats = 5;  // timed renders per configuration, one per round over the sequence
  bool count = false;
  // Median (the thesis's and the default) or minimum of the repeats. On a machine others are loading, the
  // minimum is the time the kernel takes when it gets the cores; the median includes how busy they were.
  enum class Statistic { Median, Min } statistic = Statistic::Median;  // one more, untimed render per configuration with counters (FrameRecord::counted)
  std::function<void(int done, int total)> progress;
};

// `probe` must have been built on renderer.rendered_volume / brick_grid of the configurations' down-sampling
// and brick size. Throws Error(Runtime) when a frame's image is invalid.
std::vector<FrameRecord> measure_sequence(render::Renderer& renderer, FeatureProbe& probe,
                                          const std::vector<scene::RenderConfig>& configs, const MeasureOptions& options);

// Several sequences measured in the same rounds (each keeps its own order).
std::vector<std::vector<FrameRecord>> measure_sequences(render::Renderer& renderer, FeatureProbe& probe,
                                                        const std::vector<std::vector<scene::RenderConfig>>& sequences,
                                                        const MeasureOptions& options);

// Features only (no rendering): what a predictor sees for a configuration.
FrameRecord probe_frame(render::Renderer& renderer, FeatureProbe& probe, const scene::RenderConfig& config);

}  // namespace volperf::frame
