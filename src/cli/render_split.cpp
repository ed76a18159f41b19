#include "cli/render_split.hpp"

#include <cstdio>

#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "render/split_series.hpp"

namespace volperf::cli {

nlohmann::json render_split(render::Renderer& whole, const volume::Volume& volume, const render::RenderConfig& config,
                            const SplitRequest& request, const render::Image& unsplit) {
  log::progress("rendering the split into " + std::to_string(request.parts) + " parts");
  std::unique_ptr<render::SplitRenderer> split;
  try {
    split = std::make_unique<render::SplitRenderer>(whole.session(), volume, request.parts, config,
                                                    render::ghost_margin(config), &whole);
  } catch (const std::invalid_argument& e) {
    fail_usage(std::string("--split: ") + e.what());
  }
  const render::SplitSeries s =
      render::run_split_series(*split, config, {.frames = request.frames, .warmup = request.warmup});
  log::progress_done();
  if (!s.valid) throw Error(ErrorKind::Runtime, volume.name + ": invalid split image in " + s.invalid_reason);
  nlohmann::json j = render::to_json(render::summarize(*split, s));
  if (request.compare) {
    j["image_rmse_vs_unsplit"] = render::rmse_rgb(s.first.image, unsplit);
    j["image_max_abs_vs_unsplit"] = render::max_abs_rgb(s.first.image, unsplit);
  }
  return j;
}

void print_split(const nlohmann::json& split) {
  Table t({"part", "lo", "hi", "voxels", "device bytes", "kernel ms", "rays", "samples"});
  auto triple = [](const nlohmann::json& v) {
    return std::to_string(v[0].get<int>()) + "," + std::to_string(v[1].get<int>()) + "," + std::to_string(v[2].get<int>());
  };
  for (const auto& p : split["part"])
    t.add({std::to_string(p["index"].get<int>()), triple(p["lo"]), triple(p["hi"]),
           std::to_string(p["voxels"].get<std::uint64_t>()), format_bytes(p["bytes"].get<double>()),
           format_fixed(p["kernel_ms"].get<double>(), 2), format_fixed(p["rays"].get<double>(), 0),
           format_fixed(p["samples"].get<double>() / 1e6, 2) + " M"});
  std::printf("split into %d parts (ghost margin %u voxels):\n", split["parts"].get<int>(),
              split["ghost_margin"].get<unsigned>());
  t.print();
  std::printf("slowest part %d: %.2f ms, mean %.2f ms, imbalance %.2f; compositing %.2f ms (host); frame %.2f ms\n",
              split["slowest_part"].get<int>(), split["slowest_ms"].get<double>(), split["mean_part_ms"].get<double>(),
              split["imbalance"].get<double>(), split["composite_ms"].get<double>(), split["frame_ms"].get<double>());
  if (split.contains("image_rmse_vs_unsplit"))
    std::printf("composite against the unsplit image: RMSE %.3g (max %.3g)\n",
                split["image_rmse_vs_unsplit"].get<double>(), split["image_max_abs_vs_unsplit"].get<double>());
}

}  // namespace volperf::cli
