#include "render/series.hpp"

#include <numeric>

namespace volperf::render {

double Series::mean_samples() const {
  if (counters.empty()) return 0;
  double sum = 0;
  for (const auto& c : counters) sum += double(c.samples);
  return sum / double(counters.size());
}

double Series::samples_per_second() const {
  const double ms = std::accumulate(kernel_ms.begin(), kernel_ms.end(), 0.0);
  return ms > 0 && !counters.empty() ? mean_samples() * double(counters.size()) / (ms * 1e-3) : 0;
}

RenderConfig series_frame(const RenderConfig& base, const SeriesOptions& o, int f) {
  RenderConfig c = base;
  c.rotate_y_deg = base.rotate_y_deg + f * o.degrees_per_frame;
  return c;
}

Series run_series(Renderer& renderer, const RenderConfig& base, const SeriesOptions& o) {
  Series s;
  auto frame_config = [&](int f) { return series_frame(base, o, f); };
  for (int w = 0; w < o.warmup; ++w) renderer.render(frame_config(0));
  for (int f = 0; f < o.frames; ++f) {
    FrameResult r = renderer.render(frame_config(f));
    s.kernel_ms.push_back(r.kernel_ms);
    if (!r.valid && s.valid) {
      s.valid = false;
      s.invalid_reason = "frame " + std::to_string(f) + ": " + r.invalid_reason;
    }
    if (f == 0) s.first = std::move(r);
  }
  if (o.count)
    for (int f = 0; f < o.frames; ++f) s.counters.push_back(*renderer.render(frame_config(f), {.counters = true}).counters);
  return s;
}

}  // namespace volperf::render
