#include "collect/collection_run.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "collect/records.hpp"
#include "core/error.hpp"
#include "core/util.hpp"
#include "device/session.hpp"
#include "render/device_fit.hpp"
#include "render/renderer.hpp"
#include "scene/file_pass.hpp"
#include "store/records.hpp"
#include "store/runs.hpp"
#include "store/volumes.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

namespace fs = std::filesystem;

namespace volperf::collect {

nlohmann::json CollectionRun::parameters() const {
  nlohmann::json vols = nlohmann::json::array();
  for (const auto& v : volumes) vols.push_back({{"path", v.path}, {"name", v.name}, {"content_hash", v.content_hash}});
  const char* affinity = std::getenv("POCL_AFFINITY");  // set by device::discover unless the user chose
  return {{"sequence_version", scene::sequence_version},
          {"seed", sequence_options.seed},
          {"configs", sequence_options.count},
          {"image", {sequence_options.width, sequence_options.height}},
          {"budget_ms", timing.budget_ms},
          {"min_reps", timing.min_reps},
          {"max_reps", timing.max_reps},
          {"warmup", timing.warmup},
          {"rounds", timing.rounds},
          {"bench", bench},
          {"bench_quick", bench_quick},
          {"split", split},
          {"noise_threshold", noise_threshold},
          {"pocl_affinity", affinity ? affinity : ""},
          {"volumes", vols}};
}

namespace {

std::vector<std::string> expand_volume_paths(const std::vector<std::string>& paths) {
  std::vector<std::string> out;
  for (const auto& p : paths) {
    if (fs::is_directory(p)) {
      const auto found = volume::find_volumes(p);
      if (found.empty()) fail_input(p, "directory holds no volume headers (.nhdr, .nrrd, .dat)");
      out.insert(out.end(), found.begin(), found.end());
    } else {
      out.push_back(p);
    }
  }
  return out;
}

void check_options(const CollectOptions& o) {
  if (o.configs < 1) fail_usage("--configs must be at least 1");
  if (o.width < 1 || o.height < 1) fail_usage("--image must be at least 1x1");
  if (!(o.budget_ms >= 0)) fail_usage("--budget-ms must not be negative");
  if (o.min_reps < 1 || o.max_reps < o.min_reps) fail_usage("--min-reps must be at least 1 and at most --max-reps");
  if (o.rounds < 1 || o.rounds > o.max_reps) fail_usage("--rounds must be at least 1 and at most --max-reps");
  if (o.warmup < 0) fail_usage("--warmup must not be negative");
  if (o.split < 0 || o.split > 4096 || (o.split & (o.split - 1)))
    fail_usage("--split: expected a power of two from 1 to 4096, got " + std::to_string(o.split));
  if (o.volume_paths.empty()) fail_usage("no volumes to collect (give --volumes DIR|FILE...)");
}

}  // namespace

std::vector<CollectionRun> new_runs(const store::Database& db, const CollectOptions& o,
                                    const std::vector<device::DeviceInfo>& devices) {
  check_options(o);
  const auto selected = device::select(devices, o.device_selector);
  struct Checked {
    volume::Volume volume;  // the descriptor: the voxels are read when the volume's turn comes
    volume::VolumeStats stats;
    std::string hash;
  };
  std::vector<Checked> checked;
  for (const auto& path : expand_volume_paths(o.volume_paths)) {
    // One streamed pass for its statistics and hash (bounded memory, scene/file_pass.hpp).
    scene::FilePassOptions pass_options;
    pass_options.noise_threshold = o.noise_threshold;
    pass_options.bricks = false;
    scene::FilePass pass = scene::pass_file(volume::read_header(path), pass_options);
    for (const auto& d : selected) render::check_fits_device(pass.volume, d, false);
    checked.push_back({std::move(pass.volume), pass.stats, pass.content_hash});
  }
  std::vector<CollectionVolume> planned;
  {
    store::Transaction tx(db);
    for (const auto& c : checked)
      planned.push_back({fs::absolute(c.volume.source_path).string(), c.volume.name, c.hash,
                         collect::upsert_volume(db, c.volume, c.stats, c.hash)});
    tx.commit();
  }
  std::vector<CollectionRun> runs;
  for (const auto& d : selected) {
    CollectionRun p;
    p.device = d;
    p.volumes = planned;
    p.sequence_options = {o.configs, o.seed, o.width, o.height};
    p.sequence = scene::configuration_sequence(p.sequence_options);
    p.timing = {o.budget_ms, o.min_reps, o.max_reps, o.warmup, o.rounds};
    p.bench = o.bench;
    p.bench_quick = o.bench_quick;
    p.split = o.split;
    p.noise_threshold = o.noise_threshold;
    runs.push_back(std::move(p));
  }
  return runs;
}

namespace {

// The run's own settings in the words of collect's options.
std::string settings_text(const nlohmann::json& j) {
  std::string volumes;
  for (const auto& v : j.value("volumes", nlohmann::json::array()))
    volumes += (volumes.empty() ? "" : ",") + v.value("path", std::string("?"));
  const auto image = j.value("image", nlohmann::json::array({0, 0}));
  char budget[32];
  std::snprintf(budget, sizeof budget, "%g", j.value("budget_ms", 0.0));
  return "--image " + std::to_string(image[0].get<int>()) + "x" + std::to_string(image[1].get<int>()) + " --configs " +
         std::to_string(j.value("configs", 0)) + " --seed " + std::to_string(j.value("seed", std::uint64_t(0))) +
         " --budget-ms " + budget + " --volumes " + volumes;
}

}  // namespace

CollectionRun resume_run(const store::Database& db, const std::string& ref, const std::vector<device::DeviceInfo>& devices,
                         const std::vector<std::string>& settings_given) {
  const auto q = ref == "latest" ? store::latest_unfinished_collect_run(db, util::host_name())
                                 : store::find_collect_run(db, ref);
  if (!q)
    fail_usage(ref == "latest" ? "no unfinished collection run on this host to resume"
                               : "no collection run " + ref + " in " + db.path());
  CollectionRun p;
  p.run_id = q->run_id;
  p.run_uuid = q->uuid;
  if (q->status == "complete") fail_usage("run " + p.run_uuid + " is already complete; nothing to resume");
  if (!settings_given.empty()) {
    fail_usage("--resume continues run " + p.run_uuid + " with its own settings (" +
               settings_text(nlohmann::json::parse(q->parameters)) + "); leave out " + util::join(settings_given, ", "));
  }
  const std::string fingerprint = q->device_fingerprint;
  bool found = false;
  for (const auto& d : devices)
    if (d.fingerprint == fingerprint) {
      p.device = d;
      found = true;
    }
  if (!found)
    throw Error(ErrorKind::NoDevice, "run " + p.run_uuid + " measured '" + q->device_name + "' (" + fingerprint +
                                         "), which is not present on this machine");
  const auto j = nlohmann::json::parse(q->parameters);
  if (j.value("sequence_version", 0) != scene::sequence_version)
    fail_usage("run " + p.run_uuid + " used configuration sequence version " +
               std::to_string(j.value("sequence_version", 0)) + "; this volperf generates version " +
               std::to_string(scene::sequence_version));
  p.sequence_options = {j.at("configs").get<int>(), j.at("seed").get<std::uint64_t>(), j.at("image")[0].get<int>(),
                        j.at("image")[1].get<int>()};
  p.sequence = scene::configuration_sequence(p.sequence_options);
  p.timing = {j.at("budget_ms").get<double>(), j.at("min_reps").get<int>(), j.at("max_reps").get<int>(),
              j.at("warmup").get<int>(), j.value("rounds", 1)};  // runs before rounds existed: one
  p.bench = j.at("bench").get<bool>();
  p.bench_quick = j.at("bench_quick").get<bool>();
  p.split = j.value("split", 0);  // runs before schema 13: no split
  p.noise_threshold = j.at("noise_threshold").get<double>();
  for (const auto& v : j.at("volumes")) {
    CollectionVolume pv{v.at("path"), v.at("name"), v.at("content_hash"), 0};
    const auto id = store::find_volume(db, pv.content_hash);
    if (!id) fail_input(pv.path, "volume of run " + p.run_uuid + " is missing from the database");
    pv.volume_id = *id;
    p.volumes.push_back(pv);
  }
  return p;
}

void start_run(const store::Database& db, CollectionRun& run, std::int64_t device_id) {
  store::RunStart start;
  start.kind = "collect";
  start.kernel_hash = device::kernel_source_hash();
  start.device_id = device_id;
  start.platform = run.device.platform_name + " " + run.device.platform_version;
  start.driver_version = run.device.driver_version;
  start.seed = std::int64_t(run.sequence_options.seed);
  start.parameters = run.parameters();
  const auto row = store::begin_run(db, start);
  run.run_id = row.run_id;
  run.run_uuid = row.uuid;
}

volume::Volume load_run_volume(const CollectionVolume& pv) {
  volume::Volume v = volume::load(pv.path);
  if (volume::content_hash(v) != pv.content_hash)
    fail_input(pv.path, "no longer holds the data this run started with (content hash " + pv.content_hash +
                            " expected, " + volume::content_hash(v) + " found)");
  return v;
}

}  // namespace volperf::collect
