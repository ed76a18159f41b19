#include "render/split_series.hpp"

#include <algorithm>

#include "core/stats.hpp"

namespace volperf::render {

SplitSeries run_split_series(SplitRenderer& renderer, const RenderConfig& base, const SeriesOptions& o) {
  SplitSeries s;
  const std::size_t n = renderer.parts().size();
  s.part_ms.resize(n);
  s.counters.resize(n);
  auto frame_config = [&](int f) { return series_frame(base, o, f); };
  for (int w = 0; w < o.warmup; ++w) renderer.render(frame_config(0));
  for (int f = 0; f < o.frames; ++f) {
    SplitRenderer::Frame frame = renderer.render(frame_config(f));
    for (std::size_t p = 0; p < n; ++p) {
      s.part_ms[p].push_back(frame.parts[p].kernel_ms);
      if (!frame.parts[p].valid && s.valid) {
        s.valid = false;
        s.invalid_reason = "frame " + std::to_string(f) + " part " + std::to_string(p) + ": " + frame.parts[p].invalid_reason;
      }
    }
    s.composite_ms.push_back(frame.composite_ms);
    if (f == 0) s.first = std::move(frame);
  }
  if (o.count)
    for (int f = 0; f < o.frames; ++f) {
      const SplitRenderer::Frame frame = renderer.render(frame_config(f), {.counters = true});
      for (std::size_t p = 0; p < n; ++p) s.counters[p].push_back(*frame.parts[p].counters);
    }
  return s;
}

SplitSummary summarize(const SplitRenderer& renderer, const SplitSeries& s) {
  SplitSummary out;
  out.parts = int(renderer.parts().size());
  out.ghost_margin = renderer.margin();
  if (!s.composite_ms.empty()) {
    out.composite_ms = stats::median(s.composite_ms);
    out.composite_min_ms = *std::min_element(s.composite_ms.begin(), s.composite_ms.end());
  }
  for (int i = 0; i < out.parts; ++i) {
    const RenderedPart& rp = renderer.parts()[std::size_t(i)];
    PartSummary p;
    p.index = i;
    p.lo = rp.region.lo;
    p.hi = rp.region.hi;
    p.voxels = rp.region.voxels();
    const MemoryUse mem = rp.renderer->memory();
    p.bytes = mem.volume;
    p.device_bytes = mem.total();
    p.kernel_ms = s.part_ms[std::size_t(i)].empty() ? 0 : stats::median(s.part_ms[std::size_t(i)]);
    const auto& counted = s.counters[std::size_t(i)];
    bool working_set = !counted.empty();
    double ws = 0;
    for (const FrameCounters& c : counted) {
      p.rays += double(c.rays);
      p.samples += double(c.samples);
      p.bricks_visited += double(c.bricks_visited);
      working_set = working_set && c.working_set_bytes.has_value();
      ws += double(c.working_set_bytes.value_or(0));
    }
    if (!counted.empty()) {
      const double k = double(counted.size());
      p.rays /= k;
      p.samples /= k;
      p.bricks_visited /= k;
      if (working_set) p.working_set_bytes = ws / k;
    }
    out.mean_part_ms += p.kernel_ms / out.parts;
    if (i == 0 || p.kernel_ms > out.slowest_ms) {
      out.slowest_ms = p.kernel_ms;
      out.slowest_part = i;
    }
    out.part.push_back(p);
  }
  out.imbalance = out.mean_part_ms > 0 ? out.slowest_ms / out.mean_part_ms : 1.0;
  out.frame_ms = out.slowest_ms + out.composite_ms;
  return out;
}

nlohmann::json to_json(const SplitSummary& s) {
  nlohmann::json parts = nlohmann::json::array();
  for (const PartSummary& p : s.part)
    parts.push_back({{"index", p.index}, {"lo", p.lo}, {"hi", p.hi}, {"voxels", p.voxels}, {"bytes", p.bytes},
                     {"device_bytes", p.device_bytes}, {"kernel_ms", p.kernel_ms}, {"rays", p.rays},
                     {"samples", p.samples}, {"bricks_visited", p.bricks_visited},
                     {"working_set_bytes", p.working_set_bytes ? nlohmann::json(*p.working_set_bytes) : nlohmann::json()}});
  return {{"parts", s.parts},          {"ghost_margin", s.ghost_margin}, {"composite_ms", s.composite_ms},
          {"composite_min_ms", s.composite_min_ms},
          {"slowest_part", s.slowest_part}, {"slowest_ms", s.slowest_ms}, {"mean_part_ms", s.mean_part_ms},
          {"imbalance", s.imbalance},  {"frame_ms", s.frame_ms},         {"part", parts}};
}

}  // namespace volperf::render
