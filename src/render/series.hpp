#pragma once
// A timed sequence of frames: the comparison protocol (warm-up, then N frames rotating about y) shared by
// `volperf render` and available to the collector.
#include <cstdint>
#include <vector>

#include "render/renderer.hpp"

namespace volperf::render {

struct SeriesOptions {
  int frames = 20;
  int warmup = 1;                   // untimed frames first (the first launch pays for caches and buffers)
  double degrees_per_frame = 1.0;   // frame f renders rotate_y_deg + f * degrees_per_frame
  bool count = true;                // a second, untimed pass over the same frames with counters
};

struct Series {
  std::vector<double> kernel_ms;       // per timed frame
  std::vector<FrameCounters> counters;  // per frame, from the counting pass (empty without it)
  FrameResult first;                   // frame 0 of the timed pass, with its image
  bool valid = true;
  std::string invalid_reason;          // "frame N: ..." for the first invalid frame
  double mean_samples() const;
  // Samples per second of kernel time: samples of the counting pass over the timed kernel time.
  double samples_per_second() const;
};

Series run_series(Renderer& renderer, const RenderConfig& base, const SeriesOptions& options);
// Frame f of the protocol: `base` orbited f * degrees_per_frame further about y.
RenderConfig series_frame(const RenderConfig& base, const SeriesOptions& options, int f);

}  // namespace volperf::render
