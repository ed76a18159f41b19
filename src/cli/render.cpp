// volperf render VOLUME: render with the OpenCL ray caster, time it, write the image, compare against the
// CPU reference, or sweep the step size (speed against error).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "cli/command.hpp"
#include "cli/numbers.hpp"
#include "cli/raw_options.hpp"
#include "cli/render_split.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/stats.hpp"
#include "device/discovery.hpp"
#include "render/device_fit.hpp"
#include "scene/downsample.hpp"
#include "render/probe.hpp"
#include "render/reference.hpp"
#include "render/series.hpp"
#include "volume/io.hpp"

namespace volperf::cli {
namespace {

using nlohmann::json;

struct RenderOptions {
  std::string volume, device, out, tf = "ramp", mode = "dvr", sampling = "trilinear", image = "512x512";
  std::string rotate = "0,0", sweep, sweep_steps = "0.25,0.5,1,2,4", work_group, volume_path = "auto", tf_path = "auto";
  RawOptions raw;
  scene::RenderConfig config;
  bool no_ert = false, no_ess = false, compare_reference = false;
  int frames = 20, warmup = 1, packet = -1, tile_width = 4, split = 0;
};

// The command line on top of the defaults (the comparison settings).
scene::RenderConfig build_config(RenderOptions& o) {
  scene::RenderConfig c = o.config;
  try {
    c.mode = scene::parse_mode(o.mode);
    c.sampling = scene::parse_sampling(o.sampling);
  } catch (const std::invalid_argument& e) {
    fail_usage(e.what());
  }
  const ImageSize size = parse_image_size(o.image);
  c.width = size.width;
  c.height = size.height;
  const auto rot = parse_rotation(o.rotate);
  c.rotate_x_deg = rot[0];
  c.rotate_y_deg = rot[1];
  c.ert = !o.no_ert;
  c.ess = !o.no_ess;
  c.tf = scene::resolve_transfer_function(o.tf);  // exit 3 for a bad file
  try {
    scene::validate(c);
  } catch (const std::invalid_argument& e) {
    fail_usage(e.what());
  }
  return c;
}

json counters_json(const render::Series& s) {
  json j = {{"samples_per_frame", s.mean_samples()}, {"samples_per_s", s.samples_per_second()}};
  if (s.counters.empty()) return j;
  double rays = 0, early = 0, skipped = 0, visited = 0, working_set = 0;
  bool have_working_set = true;
  for (const auto& c : s.counters) {
    have_working_set = have_working_set && c.working_set_bytes.has_value();
    working_set += double(c.working_set_bytes.value_or(0));
    rays += double(c.rays);
    early += double(c.rays_terminated_early);
    skipped += double(c.bricks_skipped);
    visited += double(c.bricks_visited);
  }
  const double n = double(s.counters.size());
  j["rays_per_frame"] = rays / n;
  j["rays_terminated_early_per_frame"] = early / n;
  j["bricks_skipped_per_frame"] = skipped / n;
  j["bricks_visited_per_frame"] = visited / n;
  j["working_set_bytes_per_frame"] = have_working_set ? json(working_set / n) : json(nullptr);
  return j;
}

void run_sweep(const Globals& g, const RenderOptions& o, render::Renderer& renderer, const scene::RenderConfig& base);

void run_render(const Globals& g, RenderOptions& o) {
  if (o.frames < 1) fail_usage("--frames must be at least 1");
  if (o.split < 0 || o.split > 4096 || (o.split & (o.split - 1)))
    fail_usage("--split: expected a power of two from 1 to 4096, got " + std::to_string(o.split));
  if (o.split && !o.sweep.empty()) fail_usage("--split and --sweep cannot be combined");
  scene::RenderConfig config = build_config(o);  // bad options and files fail before any device work
  const volume::Volume vol = volume::load(o.volume, raw_spec(o.raw));
  const auto selected = device::select(device::discover(), o.device);
  const device::DeviceInfo& info = selected.front();
  render::check_fits_device(vol, info, false);
  device::Session session(info);
  render::Renderer renderer(session, vol);
  renderer.packet = o.packet;
  renderer.packet_tile_width = o.tile_width;
  if (!o.work_group.empty()) {
    const auto wg = parse_numbers(o.work_group, ',', "--work-group");
    if (wg.size() != 2 || wg[0] < 1 || wg[1] < 1) fail_usage("--work-group: expected X,Y");
    renderer.work_group = {std::size_t(wg[0]), std::size_t(wg[1])};
  }
  // The kernel variant and volume path: as requested, else measured at start-up (render/probe.hpp).
  if (o.volume_path != "auto") {
    try {
      renderer.path = render::parse_volume_path(o.volume_path);
    } catch (const std::invalid_argument& e) {
      fail_usage(std::string("--volume-path: ") + e.what());
    }
  }
  if (o.tf_path != "auto") {
    try {
      renderer.tf_path_request = render::parse_tf_path(o.tf_path);
    } catch (const std::invalid_argument& e) {
      fail_usage(std::string("--tf-path: ") + e.what());
    }
  }
  render::PathChoice choice = render::current_path(renderer, config);
  if (o.volume_path == "auto" && o.packet < 0) {
    log::progress("probing kernel variants and volume paths");
    choice = render::probe_paths(renderer, config);
    log::progress_done();
  }
  renderer.release_other_paths(renderer.volume_path(config));  // the constructor uploaded the default layout
  if (!o.sweep.empty()) return run_sweep(g, o, renderer, config);

  log::progress("rendering " + std::to_string(o.frames) + " frames");
  const render::Series s = render::run_series(renderer, config, {.frames = o.frames, .warmup = o.warmup});
  log::progress_done();
  if (!s.valid) throw Error(ErrorKind::Runtime, o.volume + ": invalid image in " + s.invalid_reason);
  const auto summary = stats::summarize(s.kernel_ms);
  if (!o.out.empty()) render::write_image(s.first.image, o.out);

  const auto& visible = renderer.visibility(config);
  std::size_t shown = 0;
  for (auto v : visible) shown += v;
  const auto mem = renderer.memory();
  json doc = {{"volume", {{"path", o.volume}, {"name", vol.name}, {"dims", vol.dims}, {"bits", volume::bits_of(vol.storage)},
                          {"storage_bytes", vol.storage_bytes()}}},
              {"device", {{"selector", info.selector()}, {"name", info.name}, {"type", device::to_string(info.type)},
                          {"fingerprint", info.fingerprint}}},
              {"kernel", {{"variant", renderer.packet_width(config) ? "packet" : "scalar"},
                          {"rays_per_work_item", std::max(1, renderer.packet_width(config))},
                          {"work_group", renderer.work_group},
                          {"volume_path", render::to_string(renderer.volume_path(config))},
                          {"bytes_per_voxel", render::bytes_per_voxel(renderer.volume_path(config), vol.storage)},
                          {"path_choice", choice.to_json()},
                          {"tf_path", render::to_string(renderer.tf_path(config))},
                          {"build_options", renderer.build_options(config)}}},
              {"config", scene::to_json(config)},
              {"config_hash", scene::config_hash(config)},
              {"frames", o.frames},
              {"kernel_ms", s.kernel_ms},
              {"median_ms", summary.median},
              {"min_ms", summary.min},
              {"mad_ms", summary.mad},
              {"mean_ms", summary.mean},
              {"visible_bricks", shown},
              {"total_bricks", visible.size()},
              {"memory_bytes", {{"volume", mem.volume}, {"bricks", mem.bricks}, {"image", mem.image},
                                {"transfer_function", mem.transfer_function}, {"counters", mem.counters},
                                {"total", mem.total()}}},
              {"valid", s.valid}};
  const json counts = counters_json(s);
  for (const auto& [key, value] : counts.items()) doc[key] = value;
  if (!o.out.empty()) doc["out"] = o.out;
  if (o.split)
    doc["split"] = render_split(renderer, vol, config, {o.split, o.frames, o.warmup, o.compare_reference}, s.first.image);
  if (o.compare_reference) {
    log::progress("rendering the CPU reference");
    const auto ref = render::render_reference(renderer.rendered_volume(config.downsample), config);
    log::progress_done();
    doc["image_rmse"] = render::rmse_rgb(s.first.image, ref);
    doc["image_max_abs"] = render::max_abs_rgb(s.first.image, ref);
  }
  if (g.json) return print_json(doc);

  std::printf("%s: %ux%ux%u %s, %s %s, tf %s, %dx%d, step %g, ERT %s, ESS %s\n", o.volume.c_str(), vol.dims[0], vol.dims[1],
              vol.dims[2], volume::to_string(vol.storage).c_str(), o.mode.c_str(), o.sampling.c_str(),
              config.tf.name().c_str(), config.width, config.height, config.step, config.ert ? "on" : "off",
              config.ess ? "on" : "off");
  std::printf("device %s '%s', kernel %s, volume path %s (%s), transfer function from the %s\n", info.selector().c_str(),
              info.name.c_str(), doc["kernel"]["variant"].get<std::string>().c_str(),
              doc["kernel"]["volume_path"].get<std::string>().c_str(), choice.how.c_str(),
              doc["kernel"]["tf_path"].get<std::string>().c_str());
  std::printf("frame ms over %d frames: median %.2f, min %.2f, MAD %.2f\n", o.frames, summary.median, summary.min, summary.mad);
  std::printf("samples %.3g per frame, %.1f M samples/s; rays terminated early %.0f per frame; bricks visible %zu of %zu\n",
              s.mean_samples(), s.samples_per_second() / 1e6,
              doc.value("rays_terminated_early_per_frame", 0.0), shown, visible.size());
  std::printf("device memory: volume %s, bricks %s, image %s, transfer function %s (volume file %s)\n",
              format_bytes(double(mem.volume)).c_str(), format_bytes(double(mem.bricks)).c_str(),
              format_bytes(double(mem.image)).c_str(), format_bytes(double(mem.transfer_function)).c_str(),
              format_bytes(double(vol.storage_bytes())).c_str());
  if (o.compare_reference)
    std::printf("image RMSE against the CPU reference: %.5f (max %.4f)\n", doc["image_rmse"].get<double>(),
                doc["image_max_abs"].get<double>());
  if (!o.out.empty()) std::printf("image written to %s\n", o.out.c_str());
  if (o.split) print_split(doc["split"]);
}

void run_sweep(const Globals& g, const RenderOptions& o, render::Renderer& renderer, const scene::RenderConfig& base) {
  if (o.sweep != "step") fail_usage("--sweep: only 'step' is supported, got '" + o.sweep + "'");
  std::vector<double> steps = parse_numbers(o.sweep_steps, ',', "--sweep-steps");
  std::sort(steps.begin(), steps.end());
  struct Row {
    double step, median, min, samples, rmse;
  };
  std::vector<Row> rows;
  render::Image finest;
  for (double step : steps) {
    scene::RenderConfig c = base;
    c.step = step;
    try {
      scene::validate(c);
    } catch (const std::invalid_argument& e) {
      fail_usage(std::string("--sweep-steps: ") + e.what());
    }
    log::progress("step " + std::to_string(step));
    const auto s = render::run_series(renderer, c, {.frames = o.frames, .warmup = o.warmup});
    if (!s.valid) throw Error(ErrorKind::Runtime, o.volume + ": invalid image at step " + std::to_string(step) + " in " + s.invalid_reason);
    if (rows.empty()) finest = s.first.image;
    const auto sum = stats::summarize(s.kernel_ms);
    rows.push_back({step, sum.median, sum.min, s.mean_samples(), render::rmse_rgb(s.first.image, finest)});
  }
  log::progress_done();
  if (g.json) {
    json list = json::array();
    for (const auto& r : rows)
      list.push_back({{"step", r.step}, {"median_ms", r.median}, {"min_ms", r.min}, {"samples_per_frame", r.samples},
                      {"image_rmse_vs_finest", r.rmse}});
    return print_json({{"volume", o.volume}, {"sweep", "step"}, {"finest_step", steps.front()},
                       {"config", scene::to_json(base)}, {"rows", list}});
  }
  Table t({"step", "median ms", "min ms", "samples/frame", "M samples/s", "RMSE vs step " + format_fixed(steps.front(), 2)});
  for (const auto& r : rows)
    t.add({format_fixed(r.step, 2), format_fixed(r.median, 2), format_fixed(r.min, 2), format_fixed(r.samples / 1e6, 2) + " M",
           format_fixed(r.samples / (r.median * 1e3), 1), format_fixed(r.rmse, 5)});
  t.print();
}

void setup_render(CLI::App& parent, Globals& g) {
  auto o = std::make_shared<RenderOptions>();
  auto& c = o->config;
  CLI::App* cmd = parent.add_subcommand("render", "Render a volume with the OpenCL ray caster and time it");
  cmd->add_option("VOLUME", o->volume, "volume file (.dat, .nhdr, .nrrd, or raw with --dims and --type)")->required();
  add_raw_options(cmd, o->raw);
  cmd->add_option("--mode", o->mode, "dvr, mip, los or iso")->capture_default_str();
  cmd->add_option("--sampling", o->sampling, "trilinear or nearest")->capture_default_str();
  cmd->add_option("--tf", o->tf, "transfer function: a preset (ramp, bone, soft, highlight, opaque) or a CSV file")->capture_default_str();
  cmd->add_option("--image", o->image, "image size WxH")->capture_default_str();
  cmd->add_option("--step", c.step, "sample distance in voxels")->capture_default_str();
  cmd->add_option("--rotate", o->rotate, "orbit X,Y in degrees (x first, then y)")->capture_default_str();
  cmd->add_option("--distance", c.distance, "eye to centre in largest half-extents")->capture_default_str();
  cmd->add_option("--fov", c.fov_y_deg, "vertical field of view in degrees")->capture_default_str();
  cmd->add_flag("--no-ert", o->no_ert, "no early ray termination");
  cmd->add_option("--ert-threshold", c.ert_threshold, "opacity that ends a DVR ray")->capture_default_str();
  cmd->add_flag("--no-ess", o->no_ess, "no empty-space skipping");
  cmd->add_option("--brick-size", c.brick_size, "empty-space-skipping brick edge in voxels")->capture_default_str();
  cmd->add_option("--noise-threshold", c.noise_threshold, "normalised values below it are empty")->capture_default_str();
  cmd->add_option("--iso", c.iso_value, "iso value (normalised 0..1)")->capture_default_str();
  cmd->add_flag("--shading", c.shading, "Blinn-Phong shading in DVR");
  cmd->add_option("--downsample", c.downsample, "render the volume averaged over F^3 blocks (1, 2, 4, 8)")->capture_default_str();
  cmd->add_option("--los-scale", c.los_scale, "line-of-sight intensity scale")->capture_default_str();
  cmd->add_option("--frames", o->frames, "timed frames, rotating 1 degree about y per frame")->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "untimed frames first")->capture_default_str();
  cmd->add_option("--out", o->out, "write frame 0 as .png or .ppm");
  cmd->add_flag("--compare-reference", o->compare_reference, "also report image_rmse against the CPU reference");
  cmd->add_option("--split", o->split,
                  "also render the volume kd-split into N parts (a power of two), each on its own in the whole "
                  "camera, composited front to back; JSON: split");
  cmd->add_option("--sweep", o->sweep, "'step': frame time and error against the finest step for --sweep-steps");
  cmd->add_option("--sweep-steps", o->sweep_steps, "step sizes for --sweep step")->capture_default_str();
  cmd->add_option("--packet", o->packet, "rays per work-item: 0, 8 or 16 (default: 16 on CPUs, else 0)")
      ->check(CLI::IsMember({-1, 0, 8, 16}));
  cmd->add_option("--volume-path", o->volume_path,
                  "auto (measured probe at start-up, unless --packet is given), plain, pairs or image")
      ->capture_default_str();
  cmd->add_option("--tf-path", o->tf_path,
                  "packet kernel, DVR: auto (segments for short piecewise-linear functions at step 1, else the "
                  "table), table or segments")
      ->check(CLI::IsMember({"auto", "table", "segments"}))
      ->capture_default_str();
  cmd->add_option("--tile-width", o->tile_width, "packet kernel: pixels per tile row (1, 2, 4, 8 or 16)")
      ->check(CLI::IsMember({1, 2, 4, 8, 16}))
      ->capture_default_str();
  cmd->add_option("--work-group", o->work_group, "work-group X,Y in work-items (default 8,8)");
  cmd->add_option("--device", o->device, "OpenCL device (index, P:D, fingerprint or name)");
  cmd->callback([&g, o] { run_render(g, *o); });
}

VOLPERF_COMMAND("render", setup_render);

}  // namespace
}  // namespace volperf::cli
