#include "frame/measure.hpp"

#include "core/error.hpp"
#include "core/stats.hpp"
#include "render/rounds.hpp"

namespace volperf::frame {

FrameRecord probe_frame(render::Renderer& renderer, FeatureProbe& probe, const scene::RenderConfig& config) {
  FrameRecord r;
  r.config = config;
  const std::size_t updates = probe.tf_updates();
  const ProbeResult p = probe.compute(config, renderer.visibility(config));
  r.features = p.features;
  r.work = p.work;
  r.feature_us = p.us;
  r.tf_us = probe.tf_updates() != updates ? probe.last_tf_us() : 0.0;
  return r;
}

// Timings are taken in rounds over all sequences (render/rounds.hpp says why); measuring the training and
// test sequences in the same rounds keeps a burst of load from shifting one against the other.
std::vector<std::vector<FrameRecord>> measure_sequences(render::Renderer& renderer, FeatureProbe& probe,
                                                        const std::vector<std::vector<scene::RenderConfig>>& sequences,
                                                        const MeasureOptions& o) {
  std::vector<std::vector<FrameRecord>> out(sequences.size());
  std::vector<std::pair<std::size_t, std::size_t>> items;  // (sequence, position), every sequence in its own order
  for (std::size_t q = 0; q < sequences.size(); ++q)
    for (std::size_t i = 0; i < sequences[q].size(); ++i) items.emplace_back(q, i);
  const int total = int(items.size()) * o.repeats;
  int done = 0;
  render::run_rounds(o.repeats, items.size(), {.slice = [&](int round, std::size_t item) {
    const auto [q, i] = items[item];
    const scene::RenderConfig& c = sequences[q][i];
    if (round == 0) {
      out[q].push_back(probe_frame(renderer, probe, c));  // features before the frame is first rendered
      out[q].back().seq = int(i);
      for (int w = 0; w < o.warmup; ++w) renderer.render(c);
    }
    const render::FrameResult f = renderer.render(c);
    if (!f.valid) throw Error(ErrorKind::Runtime, "frame " + std::to_string(i) + ": " + f.invalid_reason);
    out[q][i].kernel_ms.push_back(f.kernel_ms);
    if (o.progress) o.progress(++done, total);
  }, .after_round = {}, .stop = {}});
  for (std::size_t q = 0; q < sequences.size(); ++q)
    for (std::size_t i = 0; i < sequences[q].size(); ++i) {
      FrameRecord& r = out[q][i];
      const auto s = stats::summarize(r.kernel_ms);
      r.median_ms = s.median;
      r.mad_ms = s.mad;
      r.min_ms = s.min;
      r.ms = o.statistic == MeasureOptions::Statistic::Min ? s.min : s.median;
      if (o.count) {
        const scene::RenderConfig& c = sequences[q][i];
        const render::FrameResult f = renderer.render(c, {.counters = true});
        r.counted = f.counters;
        r.counted_packet_samples = renderer.packet_samples(c, f);
        const scene::GroupSchedule schedule = renderer.group_schedule(c);
        const std::vector<double> pixels(f.samples_per_pixel.begin(), f.samples_per_pixel.end());
        r.counted_samples_busiest =
            scene::busiest_unit_cost(scene::group_costs(pixels, c.width, c.height, c.width, c.height, schedule), schedule);
      }
    }
  return out;
}

std::vector<FrameRecord> measure_sequence(render::Renderer& renderer, FeatureProbe& probe,
                                          const std::vector<scene::RenderConfig>& configs, const MeasureOptions& o) {
  return measure_sequences(renderer, probe, {configs}, o).front();
}

}  // namespace volperf::frame
