// volperf volumes inspect|generate|add|list: read and check volume files, make synthetic ones, and keep
// the database's volume set with each volume's statistics.
#include <filesystem>

#include "cli/command.hpp"
#include "cli/raw_options.hpp"
#include "cli/work_options.hpp"
#include "collect/records.hpp"
#include "core/error.hpp"
#include "core/host_memory.hpp"
#include "core/log.hpp"
#include "device/discovery.hpp"
#include "render/device_fit.hpp"
#include "scene/file_pass.hpp"
#include "scene/work.hpp"
#include "store/volumes.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"
#include "volume/resample.hpp"
#include "volume/stats.hpp"

namespace volperf::cli {
namespace {

using nlohmann::json;

struct ReadOptions {  // how to read files and what statistics to compute, shared by inspect and add
  RawOptions raw;
  double noise_threshold = volume::default_noise_threshold;
  unsigned brick_size = volume::default_brick_size;
};

void add_read_options(CLI::App* cmd, ReadOptions& o) {
  add_raw_options(cmd, o.raw);
  cmd->add_option("--noise-threshold", o.noise_threshold,
                  "normalised value (0..1) a voxel must exceed to count as filled")
      ->capture_default_str();
  cmd->add_option("--brick-size", o.brick_size, "edge of the empty-space-skipping bricks in voxels")
      ->capture_default_str();
}

json histogram_summary(const volume::VolumeStats& s, bool counts) {
  std::size_t nonempty = 0, mode = 0;
  for (std::size_t b = 0; b < s.histogram.size(); ++b) {
    nonempty += s.histogram[b] > 0;
    if (s.histogram[b] > s.histogram[mode]) mode = b;
  }
  const double last = double(s.histogram.size() - 1);
  json j = {{"bins", s.histogram.size()},  {"mean", s.mean},
            {"p01", volume::histogram_quantile(s, 0.01)}, {"p50", volume::histogram_quantile(s, 0.5)},
            {"p99", volume::histogram_quantile(s, 0.99)}, {"mode", double(mode) / last},
            {"nonempty_bins", nonempty}};
  if (counts) j["counts"] = s.histogram;
  return j;
}

json describe(const volume::Volume& v, const volume::VolumeStats& s, const std::string& hash, bool counts) {
  json j = {{"path", v.source_path},
            {"name", v.name},
            {"format", v.format},
            {"encoding", v.encoding},
            {"data_path", v.data_path},
            {"dims", {v.dims[0], v.dims[1], v.dims[2]}},
            {"voxels", v.voxel_count()},
            {"value_type", volume::to_string(v.source_type)},
            {"bits", volume::bits_of(v.source_type)},
            {"storage", volume::to_string(v.storage)},
            {"file_bytes", v.file_bytes},
            {"disk_bytes", v.disk_bytes},
            {"storage_bytes", v.storage_bytes()},
            {"spacing", {v.spacing[0], v.spacing[1], v.spacing[2]}},
            {"value_min", v.value_min},
            {"value_max", v.value_max},
            {"noise_threshold", s.noise_threshold},
            {"fill_fraction", s.fill_fraction},
            {"brick_size", s.brick_size},
            {"bricks", {s.bricks[0], s.bricks[1], s.bricks[2]}},
            {"brick_occupancy", s.brick_occupancy},
            {"histogram", histogram_summary(s, counts)},
            {"content_hash", hash}};
  if (!v.generator_kind.empty()) j["generator"] = {{"kind", v.generator_kind}, {"seed", v.generator_seed}};
  return j;
}

std::string dims_text(const std::array<std::uint32_t, 3>& d) {
  return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", x);
  return buf;
}

void print_description(const json& j) {
  auto line = [](const char* key, const std::string& value) { std::printf("%-16s %s\n", key, value.c_str()); };
  const auto& h = j["histogram"];
  line("file", j["path"]);
  line("format", j["format"].get<std::string>() + " (" + j["encoding"].get<std::string>() + "), data in " +
                     j["data_path"].get<std::string>());
  line("dims", j["dims"][0].dump() + " x " + j["dims"][1].dump() + " x " + j["dims"][2].dump() + " (" +
                   j["voxels"].dump() + " voxels)");
  line("type", j["value_type"].get<std::string>() + " (" + j["bits"].dump() + " bits), stored as " +
                   j["storage"].get<std::string>());
  line("file bytes", j["file_bytes"].dump() + " (" + j["disk_bytes"].dump() + " on disk)");
  line("spacing", j["spacing"][0].dump() + " " + j["spacing"][1].dump() + " " + j["spacing"][2].dump());
  line("value range", number(j["value_min"]) + " .. " + number(j["value_max"]));
  line("fill", format_fixed(j["fill_fraction"], 4) + " (voxels above noise threshold " +
                   format_fixed(j["noise_threshold"], 3) + ")");
  line("bricks", j["brick_size"].dump() + "^3, grid " + j["bricks"][0].dump() + "x" + j["bricks"][1].dump() + "x" +
                     j["bricks"][2].dump() + ", occupancy " + format_fixed(j["brick_occupancy"], 4));
  line("histogram", "mean " + format_fixed(h["mean"], 4) + ", p01 " + format_fixed(h["p01"], 3) + ", p50 " +
                        format_fixed(h["p50"], 3) + ", p99 " + format_fixed(h["p99"], 3) + ", " +
                        h["nonempty_bins"].dump() + " of 256 bins used");
  line("content hash", j["content_hash"]);
}

// The pass options of inspect and add: their statistics options, and the brick summary only for --work.
scene::FilePassOptions pass_options(const ReadOptions& o, bool bricks) {
  scene::FilePassOptions p;
  p.noise_threshold = o.noise_threshold;
  p.stats_brick_size = o.brick_size;
  p.bricks = bricks;
  return p;
}

// --name of generate and resample: a stem, the folder being --out-dir's.
void check_stem(const std::string& name) {
  if (name.find_first_of("/\\") != std::string::npos || name == "." || name == "..")
    fail_usage("--name '" + name + "' must be a file stem without a path: the files go into --out");
}

// What generate and resample print: the files written (and, with --json, `facts` about them).
void print_written(const Globals& g, nlohmann::json facts, const volume::GeneratedFiles& made) {
  const auto& f = made.files;
  if (g.json) {
    facts["content_hash"] = made.content_hash;
    facts["seconds"] = made.seconds;
    facts["files"] = {{"raw", f.raw}, {"dat", f.dat}, {"nhdr", f.nhdr}};
    return print_json(facts);
  }
  std::printf("%s\n%s\n%s\n", f.raw.c_str(), f.dat.c_str(), f.nhdr.c_str());
}

struct InspectOptions {
  std::string file, device;
  bool counts = false;
  ReadOptions read;
  WorkOptions work;
};

void run_inspect(const Globals& g, const InspectOptions& o) {
  const volume::Header header = volume::read_header(o.file, raw_spec(o.read.raw));
  const std::vector<scene::RenderConfig> frames = o.work.enabled ? work_frames(o.work) : std::vector<scene::RenderConfig>{};
  // One pass over the file in bounded memory: statistics, hash and (for --work) the brick summary.
  scene::FilePassOptions options = pass_options(o.read, o.work.enabled);
  if (!frames.empty()) options.work_brick_size = frames.front().brick_size;
  const scene::FilePass pass = scene::pass_file(header, options);
  const volume::Volume& v = pass.volume;
  json j = describe(v, pass.stats, pass.content_hash, o.counts);
  j["pass_seconds"] = pass.seconds;
  if (o.work.enabled) j["work"] = work_json(scene::estimate_work(pass.bricks, frames), o.work.collect_sequence);
  if (!o.device.empty()) {
    const auto chosen = device::select(device::discover(), o.device).front();
    render::check_fits_device(v, chosen);
    j["device"] = {{"selector", chosen.selector()}, {"name", chosen.name}, {"fits", true}};
  }
  if (g.json) return print_json(j);
  print_description(j);
  if (j.contains("device")) std::printf("%-16s fits %s\n", "device", j["device"]["name"].get<std::string>().c_str());
  if (j.contains("work")) {
    const json& w = j["work"];
    std::printf("%-16s %.4g rays, %.4g samples, %.4g bricks visited (%.4g skipped), working set %s per frame (%s; "
                "estimated in %.1f ms)\n", "work", w["rays"].get<double>(), w["samples"].get<double>(),
                w["bricks_visited"].get<double>(), w["bricks_skipped"].get<double>(),
                format_bytes(w["working_set_bytes"].get<double>()).c_str(), w["over"].get<std::string>().c_str(),
                w["estimate_ms"].get<double>());
  }
}

struct GenerateOptions {
  std::string kind, out, type = "uint8", name;
  std::vector<std::uint32_t> dims;
  std::uint64_t seed = 1;
};

void run_generate(const Globals& g, const GenerateOptions& o) {
  const auto type = *volume::parse_value_type(o.type);
  const std::array<std::uint32_t, 3> dims{o.dims[0], o.dims[1], o.dims[2]};
  check_stem(o.name);
  // Written slab by slab on every core, so any size that fits the disk can be made; one that does not is
  // refused before a byte is written.
  const double bytes = double(dims[0]) * dims[1] * dims[2] * volume::bytes_of(type);
  std::filesystem::path existing = std::filesystem::absolute(o.out);
  while (!existing.empty() && !std::filesystem::exists(existing) && existing != existing.parent_path())
    existing = existing.parent_path();
  std::error_code ec;
  const auto space = std::filesystem::space(existing, ec);
  if (!ec && bytes > double(space.available))
    fail_usage("volumes generate --dims " + dims_text(dims) + " " + o.type + " needs " + format_bytes(bytes) +
               " of disk for its .raw file, more than the " + format_bytes(double(space.available)) + " free in " +
               existing.string());
  const std::string stem = o.name.empty() ? o.kind + "_" + dims_text(dims) + "_" + o.type : o.name;
  print_written(g, {{"kind", o.kind}, {"seed", o.seed}, {"dims", dims}, {"value_type", o.type}},
                volume::write_generated(o.kind, dims, o.seed, type, o.out, stem));
}

struct ResampleOptions {
  std::string file, out, name;
  std::vector<std::uint32_t> dims;
};

void run_resample(const Globals& g, const ResampleOptions& o) {
  const std::array<std::uint32_t, 3> dims{o.dims[0], o.dims[1], o.dims[2]};
  check_stem(o.name);
  const volume::Header header = volume::read_header(o.file);
  const std::string stem = o.name.empty() ? volume::descriptor(header).name + "_resampled_" + dims_text(dims) : o.name;
  print_written(g, {{"source", o.file}, {"dims", dims}}, volume::resample(header, dims, o.out, stem));
}

struct AddOptions {
  std::vector<std::string> paths;
  ReadOptions read;
};

struct Prepared {
  volume::Volume meta;  // descriptor only: the voxels are released once hashed and counted
  volume::VolumeStats stats;
  std::string hash;
};

std::vector<std::string> expand(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const auto& p : paths) {
    if (!std::filesystem::is_directory(p)) {
      files.push_back(p);
      continue;
    }
    const auto found = volume::find_volumes(p);
    if (found.empty()) fail_input(p, "no volume headers (.nhdr, .nrrd, .dat) in this directory");
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

void run_add(const Globals& g, const AddOptions& o) {
  // Every file is read and checked before the database is opened, so one bad file adds nothing at all.
  std::vector<Prepared> ready;
  for (const auto& file : expand(o.paths)) {
    log::progress("reading " + file);
    // One streamed pass for the statistics and hash: any size, in bounded memory.
    scene::FilePass pass = scene::pass_file(volume::read_header(file, raw_spec(o.read.raw)), pass_options(o.read, false));
    Prepared p{{}, pass.stats, pass.content_hash};
    volume::Volume v = std::move(pass.volume);
    v.source_path = std::filesystem::absolute(file).lexically_normal().string();  // usable from any directory
    p.meta = std::move(v);
    ready.push_back(std::move(p));
  }
  log::progress_done();
  auto db = store::Database::open(g.db_path);
  json added = json::array();
  Table table({"id", "status", "name", "dims", "bits", "file bytes", "fill", "bricks", "path"});
  for (const auto& p : ready) {
    store::Transaction tx(db);
    const bool existed = store::find_volume(db, p.hash).has_value();
    const auto id = collect::upsert_volume(db, p.meta, p.stats, p.hash);
    tx.commit();
    const std::string status = existed ? "updated" : "added";
    added.push_back({{"volume_id", id}, {"status", status}, {"name", p.meta.name}, {"path", p.meta.source_path},
                     {"content_hash", p.hash}, {"fill_fraction", p.stats.fill_fraction},
                     {"brick_occupancy", p.stats.brick_occupancy}});
    table.add({std::to_string(id), status, p.meta.name, dims_text(p.meta.dims),
               std::to_string(volume::bits_of(p.meta.source_type)), std::to_string(p.meta.file_bytes),
               format_fixed(p.stats.fill_fraction, 4), format_fixed(p.stats.brick_occupancy, 4), p.meta.source_path});
  }
  if (g.json) return print_json({{"path", g.db_path}, {"volumes", added}});
  table.print();
}

void run_list(const Globals& g) {
  auto db = store::Database::open(g.db_path, {.create = false, .read_only = true});
  json list = json::array();
  Table table({"id", "name", "format", "dims", "bits", "file bytes", "fill", "bricks", "path"});
  for (const auto& r : store::list_volumes(db)) {
    auto opt = [](const std::optional<double>& x) { return x ? format_fixed(*x, 4) : std::string("-"); };
    list.push_back({{"volume_id", r.volume_id}, {"content_hash", r.content_hash}, {"name", r.name},
                    {"format", r.format}, {"path", r.path ? json(*r.path) : json()}, {"dims", r.dims},
                    {"bits", r.bits}, {"value_type", r.value_type}, {"file_bytes", r.file_bytes},
                    {"fill_fraction", r.fill_fraction ? json(*r.fill_fraction) : json()},
                    {"brick_occupancy", r.brick_occupancy ? json(*r.brick_occupancy) : json()}});
    table.add({std::to_string(r.volume_id), r.name, r.format,
               std::to_string(r.dims[0]) + "x" + std::to_string(r.dims[1]) + "x" + std::to_string(r.dims[2]),
               std::to_string(r.bits), std::to_string(r.file_bytes), opt(r.fill_fraction), opt(r.brick_occupancy),
               r.path.value_or("")});
  }
  if (g.json) return print_json({{"path", g.db_path}, {"volumes", list}});
  table.print();
}

void setup_volumes(CLI::App& parent, Globals& g) {
  CLI::App* cmd = parent.add_subcommand("volumes", "Inspect, generate and store volume data sets");
  cmd->require_subcommand(1, 1);

  auto inspect = std::make_shared<InspectOptions>();
  CLI::App* i = cmd->add_subcommand("inspect", "Read and check a volume file; print its descriptor and statistics");
  i->add_option("FILE", inspect->file, ".dat, .nhdr, .nrrd, or a bare raw file with --dims and --type")->required();
  add_read_options(i, inspect->read);
  i->add_flag("--histogram", inspect->counts, "include all 256 histogram counts in --json output");
  i->add_option("--device", inspect->device, "also check that the volume fits this OpenCL device");
  add_work_options(i, inspect->work);
  i->callback([&g, inspect, i] {
    if (!inspect->work.enabled && work_options_given(*i)) fail_usage("--image, --tf, --mode, --step, --rotate and --collect-sequence need --work");
    run_inspect(g, *inspect);
  });

  auto gen = std::make_shared<GenerateOptions>();
  CLI::App* ge = cmd->add_subcommand("generate", "Write a synthetic volume as .raw with .dat and .nhdr headers");
  ge->add_option("--kind", gen->kind, "phantom, cloud, shell, marschner-lobb or sphere")
      ->required()
      ->check(CLI::IsMember(volume::generator_kinds()));
  ge->add_option("--dims", gen->dims, "size X Y Z")->expected(3)->required();
  ge->add_option("--out-dir,--out", gen->out, "output directory, created with any missing parents (--out: the old name)")->required();
  ge->add_option("--seed", gen->seed, "seed of the phantom and cloud kinds")->capture_default_str();
  ge->add_option("--type", gen->type, "uint8 or uint16")->check(CLI::IsMember({"uint8", "uint16"}))->capture_default_str();
  ge->add_option("--name", gen->name, "file stem (default KIND_XxYxZ_TYPE)");
  ge->callback([&g, gen] { run_generate(g, *gen); });

  auto rs = std::make_shared<ResampleOptions>();
  CLI::App* r = cmd->add_subcommand("resample", "Resample a volume file to other dimensions (trilinear, streamed) as .raw "
                                                "with .dat and .nhdr headers");
  r->add_option("FILE", rs->file, ".dat, .nhdr or .nrrd")->required();
  r->add_option("--dims", rs->dims, "size X Y Z of the result")->expected(3)->required();
  r->add_option("--out-dir,--out", rs->out, "output directory, created with any missing parents")->required();
  r->add_option("--name", rs->name, "file stem (default NAME_resampled_XxYxZ)");
  r->callback([&g, rs] { run_resample(g, *rs); });

  auto add = std::make_shared<AddOptions>();
  CLI::App* a = cmd->add_subcommand("add", "Store volumes and their statistics in the database (keyed by content)");
  a->add_option("FILE", add->paths, "volume files, or directories of .nhdr/.nrrd/.dat headers")->required();
  add_read_options(a, add->read);
  a->callback([&g, add] { run_add(g, *add); });

  cmd->add_subcommand("list", "Volumes in the database with their statistics")->callback([&g] { run_list(g); });
}

VOLPERF_COMMAND("volumes", setup_volumes);

}  // namespace
}  // namespace volperf::cli
