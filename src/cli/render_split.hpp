#pragma once
// render --split N: the sort-last split of the volume rendered part by part in the whole camera and
// composited (render/split.hpp), beside the unsplit render of the same frames.
#include <nlohmann/json.hpp>

#include "render/renderer.hpp"

namespace volperf::cli {

struct SplitRequest {
  int parts = 0;  // 0: no split
  int frames = 20, warmup = 1;
  bool compare = false;  // --compare-reference: the composite against the unsplit image
};

// Renders the split with the kernel settings of `whole` and returns render --json's "split" object;
// `unsplit` is frame 0 of the unsplit series (the same camera).
nlohmann::json render_split(render::Renderer& whole, const volume::Volume& volume, const render::RenderConfig& config,
                            const SplitRequest& request, const render::Image& unsplit);
// The human output: one line per part, then the slowest part, imbalance and compositing time.
void print_split(const nlohmann::json& split);

}  // namespace volperf::cli
