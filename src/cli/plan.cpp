// volperf plan: which GPUs render this volume at this frame rate, how sure is that, what does it cost.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <utility>

#include "cli/command.hpp"
#include "cli/plan_output.hpp"
#include "cli/plan_workload.hpp"
#include "core/output.hpp"
#include "core/error.hpp"
#include "core/host_memory.hpp"
#include "core/log.hpp"
#include "core/util.hpp"
#include "model/model.hpp"
#include "plan/planner.hpp"
#include "plan/split_plan.hpp"
#include "plan/volume_file.hpp"
#include "plan/workload.hpp"
#include "scene/work_split.hpp"
#include "store/database.hpp"
#include "scene/sequence.hpp"
#include "scene/work.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

namespace volperf::cli {
namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

constexpr double min_fps = 0.001, max_fps = 100000;  // --target-ms: 0.01 ms to 1000 s
constexpr double max_file_size = 1e18;
constexpr std::uint32_t max_dim = 1u << 20;

struct PlanOptions {
  std::string volume, image = "512x512", vendor, model, catalog;
  std::optional<double> file_size, fps, budget_ms, max_price;
  std::vector<std::uint32_t> dims;
  std::optional<unsigned> bits;
  std::optional<int> top;
  std::string gpus;  // --gpus N|auto
  bool not_resident = false;
  std::string workload, prices, format = "table", out;
};

// --gpus: a power of two from 1 to plan::max_split_gpus, or "auto" (unset).
std::optional<int> parse_gpus(const std::string& text) {
  if (text == "auto") return std::nullopt;
  const std::string limits = "--gpus must be auto or a power of two from 1 to " + std::to_string(plan::max_split_gpus);
  if (text.empty() || text.size() > 3 || text.find_first_not_of("0123456789") != std::string::npos) fail_usage(limits + ", not '" + text + "'");
  const int n = std::stoi(text);
  if (n < 1 || n > plan::max_split_gpus || (n & (n - 1)) != 0) fail_usage(limits + ", not " + text);
  return n;
}

plan::PlanRequest request_from(const PlanOptions& o, std::optional<volume::Header>& header) {
  plan::PlanRequest r;
  if (o.volume.empty() == !o.file_size) fail_usage(o.volume.empty() ? "give --volume FILE or --file-size BYTES"
                                                                    : "--volume and --file-size exclude each other");
  if (o.fps && o.budget_ms) fail_usage("--fps and --target-ms exclude each other: give one target");
  // Ranges beyond any real frame rate or size are usage errors, so nothing prints a 300-digit frame time.
  if (o.fps && !(*o.fps >= min_fps && *o.fps <= max_fps))
    fail_usage("--fps must be " + number_text(min_fps) + " to " + number_text(max_fps) + " frames per second, not " +
               number_text(*o.fps));
  if (o.budget_ms && !(*o.budget_ms >= 1000 / max_fps && *o.budget_ms <= 1000 / min_fps))
    fail_usage("--target-ms must be " + number_text(1000 / max_fps) + " to " + number_text(1000 / min_fps) +
               " milliseconds per frame, not " + number_text(*o.budget_ms));
  if (o.top && *o.top < 1) fail_usage("--top must be at least 1");
  if (o.max_price && !(*o.max_price > 0)) fail_usage("--max-price must be a positive number of US dollars");
  const ImageSize image = parse_image_size(o.image);
  r.width = image.width;
  r.height = image.height;
  if (o.fps) r.fps = *o.fps, r.budget_ms = 1000.0 / *o.fps;
  if (o.budget_ms) r.budget_ms = *o.budget_ms;
  r.max_price = o.max_price;
  r.top = o.top;
  if (!o.vendor.empty()) {
    for (const char* v : {"NVIDIA", "AMD", "Intel"})
      if (util::to_lower(o.vendor) == util::to_lower(v)) r.vendor = v;
    if (!r.vendor) fail_usage("--vendor: '" + o.vendor + "' is not one of NVIDIA, AMD, Intel");
  }
  if (!o.model.empty()) {
    try {
      if (!model::make_model(o.model)->handles(model::Scheme::UnseenGpu))
        fail_usage("--model " + o.model + " cannot predict an unseen GPU");
    } catch (const std::invalid_argument& e) {
      fail_usage(std::string("--model: ") + e.what());
    }
    r.model = o.model;
  }

  if (!o.volume.empty()) {
    if (!o.dims.empty() || o.bits) fail_usage("--dims and --bits describe --file-size; a --volume file has its own");
    // The header now (a bad one is bad input before the database is opened); the voxels, or the pass cache,
    // once the database says at which image the work is estimated (work_image).
    const volume::Header& h = header.emplace(volume::read_header(o.volume));
    const volume::Volume v = volume::descriptor(h);
    r.label = v.name;
    r.shape = {double(v.file_bytes), v.dims, volume::bits_of(v.source_type)};
    return r;
  }
  if (!(*o.file_size >= 1 && *o.file_size <= max_file_size) || *o.file_size != std::floor(*o.file_size))
    fail_usage("--file-size must be a whole number of bytes from 1 to 1e18 (1 EB), not " +
               number_text(*o.file_size));
  r.shape.file_bytes = *o.file_size;
  r.label = plan::format_size(*o.file_size) + " volume";
  if (o.dims.empty() != !o.bits) fail_usage("--dims X Y Z and --bits B go together");
  if (!o.dims.empty()) {
    if (o.dims.size() != 3 || o.dims[0] == 0 || o.dims[1] == 0 || o.dims[2] == 0 || o.dims[0] > max_dim ||
        o.dims[1] > max_dim || o.dims[2] > max_dim)
      fail_usage("--dims needs three sizes X Y Z, each 1 to " + std::to_string(max_dim));
    if (*o.bits != 8 && *o.bits != 16 && *o.bits != 32) fail_usage("--bits must be 8, 16 or 32");
    const double implied = double(o.dims[0]) * o.dims[1] * o.dims[2] * *o.bits / 8;
    if (implied != *o.file_size)
      fail_usage("--file-size " + format_fixed(*o.file_size, 0) + " disagrees with --dims " + std::to_string(o.dims[0]) +
                 " " + std::to_string(o.dims[1]) + " " + std::to_string(o.dims[2]) + " --bits " + std::to_string(*o.bits) +
                 " (" + format_fixed(implied, 0) + " bytes)");
    r.shape.dims = std::array<std::uint32_t, 3>{o.dims[0], o.dims[1], o.dims[2]};
    r.shape.bits = *o.bits;
    r.label = std::to_string(o.dims[0]) + "x" + std::to_string(o.dims[1]) + "x" + std::to_string(o.dims[2]) + " " +
              std::to_string(*o.bits) + "-bit volume";
  }
  return r;
}

// Read-write so cross-validations can be cached; a database this user may not write, or in a folder where
// its journal cannot be created, is read as it is (read-only, nothing created) and the cache is skipped.
// The image the work is estimated at: the collected pixel count in the requested aspect (the request itself
// when it has that many pixels).
std::pair<int, int> work_image(double collected_pixels, int width, int height) {
  if (!(collected_pixels > 0) || std::abs(double(width) * height - collected_pixels) < 0.5) return {width, height};
  const double aspect = double(width) / height;
  const int w = std::max(1, int(std::lround(std::sqrt(collected_pixels * aspect))));
  return {w, std::max(1, int(std::lround(collected_pixels / w)))};
}

// How the file's statistics and work were found: the pass cache or a pass over the voxels, and its cost.
nlohmann::json volume_file_json(const plan::VolumeFile& f) {
  nlohmann::json j = {{"content_hash", f.content_hash},
                      {"pass_cached", f.pass_cached},
                      {"summary_cached", f.summary_cached},
                      {"work_cached", f.work_cached},
                      {"pass_seconds", f.pass_seconds},
                      {"lookup_ms", f.lookup_ms},
                      {"voxel_bytes", f.volume.file_bytes},
                      {"note", f.note}};
  if (f.work.summary_brick_size) j["summary_brick_size"] = f.work.summary_brick_size;
  return j;
}

// Each split part's work from the file's voxels, which needs the whole volume in memory: only where it fits
// a quarter of the memory available now. Beyond that the parts are timed by the size model at their own
// sizes (SplitRequest::part_work unset), so plan --gpus and plan --workload stay in bounded memory on a file
// of any size, and say so.
std::function<scene::SplitWorkEstimate(const scene::Split&)> split_part_work(const std::string& path, double voxel_bytes,
                                                                            int width, int height) {
  const double limit = host::available_memory_bytes() / 4;
  if (limit > 0 && voxel_bytes > limit) {
    log::warn(path + ": " + plan::format_size(voxel_bytes) + " of voxels is more than a quarter of the memory available (" +
              plan::format_size(4 * limit) + "): each split part is timed by the size model at its own size, not by "
              "its estimated work");
    return {};
  }
  auto volume = std::make_shared<std::optional<volume::Volume>>();
  return [volume, path, width, height](const scene::Split& s) {
    if (!*volume) volume->emplace(volume::load(path));
    return scene::estimate_split_work(**volume, s, scene::configuration_sequence({.width = width, .height = height}));
  };
}

store::Database open_database(const std::string& path, bool& writable) {
  const std::filesystem::path file(path);
  const std::string dir = file.has_parent_path() ? file.parent_path().string() : ".";
  writable = ::access(path.c_str(), W_OK) == 0 && ::access(dir.c_str(), W_OK) == 0;
  if (!writable)
    log::verbose(path + ": not writable here; reading it read-only, cross-validations are computed but not cached");
  return store::Database::open(path, {.create = false, .read_only = !writable});
}

void run_plan(const Globals& g, const PlanOptions& o, bool image_given, bool gpus_given) {
  std::optional<int> gpus;
  if (gpus_given) gpus = parse_gpus(o.gpus);
  if (o.not_resident && !gpus_given) fail_usage("--not-resident goes with --gpus");
  std::optional<volume::Header> header;
  plan::PlanRequest request = request_from(o, header);  // usage errors before any file is touched
  auto catalog = plan::load_catalog(o.catalog.empty() ? std::nullopt : std::optional<std::string>(o.catalog));
  if (!o.prices.empty()) plan::apply_prices(catalog, o.prices);
  bool writable = false;
  auto db = open_database(g.db_path, writable);
  if (!image_given) {  // the collected image: the usual plan then shows measured rows as measured
    const double pixels = model::common_collect_pixels(db), side = std::round(std::sqrt(pixels));
    if (side * side == pixels) request.width = request.height = int(side);
  }
  std::optional<plan::VolumeFile> file;
  if (header && !plan::time_reaches(db, request.shape.file_bytes)) {
    // Memory rows only (plan::plan says why): no collected volume has this size, so the file is not read.
    log::verbose(o.volume + ": its size is beyond what this database's time models reach; the file is not read");
  } else if (header) {
    // The work of the collector's default sequence (what the collected times average over): the work model's
    // input for a volume that was never collected. It is estimated at the collected image, where the model's
    // rates were fitted: fitted at 512x512 and asked at 256x256 on this machine's PoCL they missed by a median
    // 79 %, the pixel rule from 512x512 by 16 % (notes, issue 13), so another image goes by the pixel rule.
    // One pass over the file in bounded memory, or none when the pass cache knows it (plan/volume_file.hpp).
    const auto [w, h] = work_image(model::common_collect_pixels(db), request.width, request.height);
    file = plan::read_volume_file(db, writable, o.volume, scene::configuration_sequence({.width = w, .height = h}));
    request.content_hash = file->content_hash;
    request.fill = file->stats.fill_fraction;
    request.work = file->work;
    if (!file->note.empty()) log::info(file->note);
  }
  if (gpus_given) {
    plan::SplitRequest split{gpus, !o.not_resident, {}};
    if (header) {
      // Each part's work over the same frames as the whole volume's, from the voxels (loaded once, on the first
      // split asked for: each part is cut out and summarised on its own bricks), where they fit in memory.
      const auto [w, h] = work_image(model::common_collect_pixels(db), request.width, request.height);
      split.part_work = split_part_work(o.volume, double(header->voxel_bytes()), w, h);
    }
    const plan::SplitPlanResult result = plan::plan_split(db, writable, catalog, request, split);
    if (g.json || o.format == "json") print_json(split_plan_json(result));
    else print_split_plan(result);
    for (const auto& w : result.warnings) log::warn(w);
    return;
  }
  const plan::PlanResult result = plan::plan(db, writable, catalog, request);
  if (g.json || o.format == "json") {
    nlohmann::json j = plan_json(result);
    if (file) j["volume_file"] = volume_file_json(*file);
    print_json(j);
  } else {
    print_plan(result);
  }
  for (const auto& w : result.warnings) log::warn(w);
}

// plan --workload: each session's request as plan builds one (its volume file read once, through the pass
// cache), then the fleets.
void run_workload(const Globals& g, const PlanOptions& o, CLI::App* cmd) {
  for (const char* single : {"--volume", "--file-size", "--dims", "--bits", "--fps", "--target-ms", "--image", "--vendor",
                             "--max-price", "--top", "--model", "--gpus", "--not-resident"})
    if (cmd->count(single)) fail_usage(std::string("--workload gives the sessions, their images and rates: leave out ") + single);
  if (o.format == "html" && g.json) fail_usage("--json and --format html exclude each other");
  const plan::Workload w = plan::load_workload(o.workload);
  auto catalog = plan::load_catalog(o.catalog.empty() ? std::nullopt : std::optional<std::string>(o.catalog));
  if (!o.prices.empty()) plan::apply_prices(catalog, o.prices);
  bool writable = false;
  auto db = open_database(g.db_path, writable);
  std::vector<plan::WorkloadInput> inputs;
  for (const auto& s : w.sessions) {
    plan::WorkloadInput in;
    plan::PlanRequest& r = in.request;
    r.label = s.name;
    r.width = s.width, r.height = s.height;
    r.shape = s.shape;
    if (s.volume.empty()) {
      in.volume_key = "size:" + number_text(s.shape.file_bytes) + (s.shape.dims ? ":" + std::to_string((*s.shape.dims)[0]) + "x" +
                      std::to_string((*s.shape.dims)[1]) + "x" + std::to_string((*s.shape.dims)[2]) : "");
    } else {
      const volume::Header h = volume::read_header(s.volume);
      const volume::Volume v = volume::descriptor(h);
      r.label = s.name + " (" + v.name + ")";
      r.shape = {double(v.file_bytes), v.dims, volume::bits_of(v.source_type)};
      in.volume_key = "file:" + s.volume;
      const auto [w_, h_] = work_image(model::common_collect_pixels(db), s.width, s.height);
      if (plan::time_reaches(db, r.shape.file_bytes)) {
        const auto file = plan::read_volume_file(db, writable, s.volume, scene::configuration_sequence({.width = w_, .height = h_}));
        r.content_hash = file.content_hash;
        r.fill = file.stats.fill_fraction;
        r.work = file.work;
        in.volume_key = "hash:" + file.content_hash;
        if (!file.note.empty()) log::info(file.note);
      }
      in.split.part_work = split_part_work(s.volume, double(h.voxel_bytes()), w_, h_);
    }
    inputs.push_back(std::move(in));
  }
  const plan::WorkloadResult result = plan::plan_workload(db, writable, catalog, w, inputs);
  if (o.format == "html") {
    const std::string page = workload_html(result);
    if (o.out.empty()) std::fputs(page.c_str(), stdout);
    else output::write_file(o.out, page);
  } else if (g.json || o.format == "json") {
    print_json(workload_json(result));
  } else {
    print_workload(result);
  }
  for (const auto& warning : result.warnings) log::warn(warning);
}

void setup_plan(CLI::App& parent, Globals& g) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "plan", "Which GPUs render a volume at a frame rate: every catalog GPU and measured device ranked by predicted "
              "frame time, with intervals, target check, memory check and price");
  cmd->add_option("--volume", o->volume, "a volume file (.dat, .nhdr, .nrrd); matched against the collected volumes");
  cmd->add_option("--file-size", o->file_size, "or: the volume's size in bytes (dims x bytes per voxel), 1 to 1e18; "
                                               "at most x1000 beyond the collected sizes");
  cmd->add_option("--dims", o->dims, "with --file-size: the volume's X Y Z (each 1 to 1048576)")->expected(3);
  cmd->add_option("--bits", o->bits, "with --file-size: bits per voxel (8, 16 or 32)");
  cmd->add_option("--fps", o->fps, "target frames per second (0.001 to 100000)");
  // --budget-ms is the old name: in bench and collect it is a measuring time, here the target frame time.
  cmd->add_option("--target-ms,--budget-ms", o->budget_ms, "or: target milliseconds per frame (0.01 to 1000000)");
  cmd->add_option("--image", o->image,
                  "image size WIDTHxHEIGHT (default: the collected runs' image, so measured rows are as measured; "
                  "512x512 when that is not square)");
  cmd->add_option("--vendor", o->vendor, "only this vendor: NVIDIA, AMD or Intel");
  cmd->add_option("--max-price", o->max_price, "only GPUs with a launch price of at most this many US dollars");
  cmd->add_option("--top", o->top, "only the K fastest rows");
  cmd->add_option("--model", o->model, "with 3 or more measured GPUs: this registry model instead of the best by CV");
  cmd->add_option("--catalog", o->catalog, "a catalog CSV file instead of the embedded one");
  cmd->add_option("--gpus", o->gpus,
                  "sort-last split over N GPUs of each kind (a power of two up to 64), or auto: per GPU the smallest "
                  "N whose parts fit its memory and meet the target");
  cmd->add_flag("--not-resident", o->not_resident, "with --gpus: upload every part each frame (default: resident)");
  cmd->add_option("--workload", o->workload,
                  "a workload file (JSON: sessions of users, volumes, images and rates; docs/cli.md): the cheapest fleets "
                  "that serve it, with the probability every session meets its rate");
  cmd->add_option("--prices", o->prices, "a CSV gpu,price_usd[,source,date] replacing catalog prices");
  cmd->add_option("--format", o->format, "table, json, or html (--workload only: a page with its chart)")
      ->check(CLI::IsMember({"table", "json", "html"}))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "with --format html: write the page to this file instead of stdout");
  cmd->callback([&g, o, cmd] {
    if (!o->workload.empty()) return run_workload(g, *o, cmd);
    if (o->format == "html") fail_usage("--format html is for --workload; plan of one volume prints a table or JSON");
    if (!o->out.empty()) fail_usage("--out goes with --workload --format html");
    run_plan(g, *o, cmd->count("--image") > 0, cmd->count("--gpus") > 0);
  });
}

VOLPERF_COMMAND("plan", setup_plan);

}  // namespace
}  // namespace volperf::cli
