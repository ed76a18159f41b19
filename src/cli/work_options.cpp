#include "cli/work_options.hpp"

#include "cli/command.hpp"
#include "cli/numbers.hpp"
#include "core/error.hpp"
#include "scene/sequence.hpp"

namespace volperf::cli {

using nlohmann::json;

void add_work_options(CLI::App* i, WorkOptions& o) {
  i->add_flag("--work", o.enabled,
              "estimate the work of rendering it (rays, samples, bricks, working set) with a CPU brick-grid pre-pass; "
              "without the options below: the first frame `volperf render` draws with its defaults");
  i->add_option("--image", o.image, "--work: image size WxH")->capture_default_str();
  i->add_option("--tf", o.tf, "--work: transfer function preset or CSV file")->capture_default_str();
  i->add_option("--mode", o.mode, "--work: dvr, mip, los or iso")->capture_default_str();
  i->add_option("--step", o.step, "--work: sample distance in voxels")->capture_default_str();
  i->add_option("--rotate", o.rotate, "--work: orbit X,Y in degrees")->capture_default_str();
  i->add_flag("--collect-sequence", o.collect_sequence,
              "--work: the mean per frame over the collector's configuration sequence at --image (what plan uses)");
  i->add_option("--configs", o.configs, "--collect-sequence: configurations")->capture_default_str();
  i->add_option("--seed", o.seed, "--collect-sequence: sequence seed")->capture_default_str();
}

bool work_options_given(const CLI::App& cmd) {
  for (const char* name : {"--image", "--tf", "--mode", "--step", "--rotate", "--collect-sequence", "--configs", "--seed"})
    if (cmd.count(name)) return true;
  return false;
}

std::vector<scene::RenderConfig> work_frames(const WorkOptions& o) {
  const ImageSize size = parse_image_size(o.image);
  if (o.collect_sequence) {
    if (o.configs < 1) fail_usage("--configs must be at least 1");
    return scene::configuration_sequence({o.configs, o.seed, size.width, size.height});
  }
  scene::RenderConfig c;
  try {
    c.mode = scene::parse_mode(o.mode);
  } catch (const std::invalid_argument& e) {
    fail_usage(e.what());
  }
  c.width = size.width;
  c.height = size.height;
  c.step = o.step;
  const auto rot = parse_rotation(o.rotate);
  c.rotate_x_deg = rot[0];
  c.rotate_y_deg = rot[1];
  c.tf = scene::resolve_transfer_function(o.tf);  // exit 3 for a bad file
  try {
    scene::validate(c);
  } catch (const std::invalid_argument& e) {
    fail_usage(e.what());
  }
  return {c};
}

json work_json(const scene::WorkEstimate& e, bool sequence) {
  json j = {{"rays", e.work.rays},
          {"samples", e.work.samples},
          {"bricks_visited", e.work.bricks_visited},
          {"bricks_skipped", e.work.bricks_skipped},
          {"working_set_bytes", e.work.working_set_bytes},
          {"voxels_per_pixel", e.work.voxels_per_pixel},
          {"frames", e.frames},
          {"over", sequence ? "collection sequence (mean per frame)" : "one frame"},
          {"estimate_ms", e.estimate_ms},
          {"estimate_cpu_ms", e.estimate_cpu_ms}};
  // A volume of more than scene::max_summary_bricks bricks is walked on coarser ones (scene/brick_summary.hpp).
  if (e.summary_brick_size) j["summary_brick_size"] = e.summary_brick_size;
  return j;
}

}  // namespace volperf::cli
