#pragma once
// Timing one configuration: warm-up frames, then frames until both the wall-time budget and the minimum
// repetition count are reached; a frame with a kernel error or a NaN image fails the configuration
// (stored as failed, never as a time).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/stats.hpp"
#include "scene/config.hpp"
#include "render/renderer.hpp"
#include "store/database.hpp"
#include "store/splits.hpp"

namespace volperf::collect {

struct TimingOptions {
  double budget_ms = 500;
  int min_reps = 5, max_reps = 1000, warmup = 2;
  // The budget is spent in this many slices, one per round over the volume's configurations, so that a
  // spell of slow frames (on a shared host the device's speed switches every few tens of ms) touches
  // every configuration a little instead of a few configurations entirely.
  int rounds = 1;
};

struct ConfigTiming {
  bool ok = true;
  std::string reason;
  std::vector<double> samples_ms;  // kernel time of each timed frame (OpenCL profiling events)
  std::vector<bool> outliers;      // flagged, kept
  stats::Summary summary;
  std::optional<render::FrameCounters> counters;  // from one extra, untimed frame
  std::string kernel_variant, volume_path, tf_path;  // provenance: scalar/packet, plain/pairs/image, table/segments
};

ConfigTiming time_configuration(render::Renderer& renderer, const scene::RenderConfig& config,
                                const TimingOptions& options);

// The same in steps, for timing in rounds: warm-up frames, then slices of `budget_ms` / `min_reps` each
// (call once per round), then the counters frame and the summary. A failed step marks `timing` failed
// and later steps leave it alone.
// `options`: how each frame is rendered (the empty frame goes through a part view, collect/empty_frame.hpp).
void warm_up(render::Renderer& renderer, const scene::RenderConfig& config, int frames, ConfigTiming& timing,
             const render::RenderOptions& options = {});
void time_slice(render::Renderer& renderer, const scene::RenderConfig& config, double budget_ms, int min_reps,
                int max_reps, ConfigTiming& timing, const render::RenderOptions& options = {});
void finish_timing(render::Renderer& renderer, const scene::RenderConfig& config, ConfigTiming& timing);
// Runs `step` unless `timing` failed already; an OpenCL or runtime error fails `timing` instead of the
// collection (the guard of every step above).
void guarded(ConfigTiming& timing, const std::function<void()>& step);

// The configuration, its result and its samples (and its split frame, when given) in one transaction.
void store_configuration(const store::Database& db, std::int64_t run_id, std::int64_t volume_id, int seq,
                         const scene::RenderConfig& config, const ConfigTiming& timing,
                         const std::optional<store::SplitResult>& split = std::nullopt);

// A drift probe: the volume's first configuration timed again after sequence position `after_seq`.
void store_anchor(const store::Database& db, std::int64_t run_id, std::int64_t volume_id, int after_seq,
                  const ConfigTiming& timing);
// Anchors are taken after every `anchor_every`-th configuration and after the last one.
inline constexpr int anchor_every = 4;
inline bool anchor_after(int seq, int count) { return (seq + 1) % anchor_every == 0 || seq + 1 == count; }

}  // namespace volperf::collect
