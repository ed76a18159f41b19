#pragma once
// volumes inspect --work: the options that describe the scene whose work is estimated, and its JSON.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/config.hpp"
#include "scene/work.hpp"

namespace volperf::cli {

struct WorkOptions {  // defaults: the first frame `volperf render` draws with its defaults
  bool enabled = false, collect_sequence = false;
  std::string image = "512x512", tf = "ramp", mode = "dvr", rotate = "0,0";
  double step = 1.0;
  int configs = 20;
  std::uint64_t seed = 1;
};

void add_work_options(CLI::App* cmd, WorkOptions& o);
// Whether any option other than --work itself was given.
bool work_options_given(const CLI::App& cmd);
// The frames to estimate: render's first frame with the options, or the collector's sequence.
// Usage errors exit 2, an unreadable transfer-function file 3.
std::vector<scene::RenderConfig> work_frames(const WorkOptions& o);
nlohmann::json work_json(const scene::WorkEstimate& estimate, bool sequence);

}  // namespace volperf::cli
