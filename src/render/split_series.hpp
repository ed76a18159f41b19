#pragma once
// A timed sequence of split frames (render/split.hpp) with the comparison protocol of render/series.hpp
// (warm-up, frames rotating about y, a counting pass), and its summary: per part the median kernel time
// and mean work, the compositing time, the slowest part and the imbalance (slowest / mean).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/series.hpp"
#include "render/split.hpp"

namespace volperf::render {

struct SplitSeries {
  std::vector<std::vector<double>> part_ms;            // [part][timed frame]
  std::vector<std::vector<FrameCounters>> counters;    // [part][counting frame]
  std::vector<double> composite_ms;                    // per timed frame
  SplitRenderer::Frame first;                          // frame 0 of the timed pass
  bool valid = true;
  std::string invalid_reason;
};

SplitSeries run_split_series(SplitRenderer& renderer, const RenderConfig& base, const SeriesOptions& options);

struct PartSummary {
  int index = 0;
  std::array<std::uint32_t, 3> lo{}, hi{};  // the part's voxels lo..hi (scene::SplitPart)
  std::uint64_t voxels = 0;                 // lo..hi, the ghost layer included
  std::uint64_t bytes = 0;                  // device bytes of the part's volume layout (ghost margin included)
  std::uint64_t device_bytes = 0;           // all device memory its renderer holds
  double kernel_ms = 0;                     // median over the timed frames
  double rays = 0, samples = 0, bricks_visited = 0;  // mean over the counting frames
  std::optional<double> working_set_bytes;  // ESS only
};

struct SplitSummary {
  int parts = 0;
  std::uint32_t ghost_margin = 0;
  double composite_ms = 0;  // median over the timed frames
  // The fastest frame's: host time on a shared CPU swings with other load (and, on PoCL, with the device's
  // worker threads still running right after the last part's kernel), so the minimum is reported beside it.
  double composite_min_ms = 0;
  int slowest_part = 0;
  double slowest_ms = 0, mean_part_ms = 0, imbalance = 0, frame_ms = 0;
  std::vector<PartSummary> part;
};

SplitSummary summarize(const SplitRenderer& renderer, const SplitSeries& series);
// The `split` object of render --json (keys are a contract with the planner's benchmark script).
nlohmann::json to_json(const SplitSummary& summary);

}  // namespace volperf::render
