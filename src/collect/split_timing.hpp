#pragma once
// collect --split N: each configuration, once timed whole, is also rendered kd-split into N parts
// (render/split.hpp) for a few frames; the split's summary and parts become its split_result rows.
#include <map>
#include <memory>
#include <vector>

#include "render/split.hpp"
#include "store/splits.hpp"

namespace volperf::collect {

class SplitTimer {
 public:
  // `whole` is the volume's renderer (its kernel settings are the parts'); the ghost margin of each
  // down-sampling factor's split is the largest any configuration of `sequence` needs.
  SplitTimer(render::Renderer& whole, const volume::Volume& volume, int parts,
             const std::vector<scene::RenderConfig>& sequence);
  ~SplitTimer();
  // `frames` timed split frames after one warm-up, a counting pass, and the composite of frame 0 against
  // the whole renderer's frame 0.
  store::SplitResult time(const scene::RenderConfig& config, int frames);

 private:
  render::Renderer& whole_;
  const volume::Volume& volume_;
  int parts_;
  std::map<int, std::uint32_t> margins_;  // per down-sampling factor
  std::map<int, std::unique_ptr<render::SplitRenderer>> splits_;
};

}  // namespace volperf::collect
