// volperf collect: the nightly job. Micro-benchmarks, then the configuration sequence on every volume.
#include <algorithm>
#include <cstdio>

#include "cli/command.hpp"
#include "collect/collector.hpp"
#include "collect/ladder.hpp"
#include "collect/interrupt.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/paths.hpp"
#include "volume/generate.hpp"
#include "store/database.hpp"

namespace volperf::cli {
namespace {

struct CollectCli {
  collect::CollectOptions options;
  std::string image = "512x512";
  bool quick = false, no_bench = false;
  bool ladder = false;
  collect::LadderOptions ladder_options;
  std::vector<std::string> ladder_kinds;
};

// --ladder: the rungs made (or found) first, then collected like any volume set.
void add_ladder(CollectCli& c) {
  auto& l = c.ladder_options;
  if (!c.ladder_kinds.empty()) {
    l.kinds.clear();
    const auto& known = volume::generator_kinds();
    for (const auto& k : c.ladder_kinds) {
      if (k != "none" && std::find(known.begin(), known.end(), k) == known.end())
        fail_usage("--ladder-kinds: '" + k + "' is not a generator kind (phantom, cloud, shell, marschner-lobb, sphere) or none");
      if (k != "none") l.kinds.push_back(k);
    }
  }
  const auto rungs = collect::build_ladder(l);
  std::size_t made = 0;
  double seconds = 0;
  for (const auto& r : rungs) {
    c.options.volume_paths.push_back(r.path);
    made += r.made;
    seconds += r.seconds;
  }
  log::info("ladder: " + std::to_string(rungs.size()) + " rungs in " + l.dir + " (" + std::to_string(made) +
            " written now in " + format_fixed(seconds, 1) + " s)");
}

void run_collect(Globals& g, CollectCli& c, CLI::App* cmd) {
  collect::CollectOptions& o = c.options;
  // --quick: a smaller version of everything, unless an option was given explicitly.
  if (c.quick) {
    if (!cmd->count("--configs")) o.configs = 8;
    if (!cmd->count("--image")) c.image = "256x256";
    if (!cmd->count("--budget-ms")) o.budget_ms = 100;
    if (!cmd->count("--min-reps")) o.min_reps = 3;
    if (!cmd->count("--warmup")) o.warmup = 1;
    o.bench_quick = true;
  }
  const ImageSize image = parse_image_size(c.image);
  o.width = image.width;
  o.height = image.height;
  o.bench = !c.no_bench;
  if (c.ladder) {
    if (o.resume) fail_usage("--ladder and --resume exclude each other: a resumed run keeps its volumes");
    add_ladder(c);
  } else if (cmd->count("--ladder-dir") || cmd->count("--ladder-edges") || cmd->count("--ladder-kinds") ||
             cmd->count("--ladder-sources")) {
    fail_usage("--ladder-dir, --ladder-edges, --ladder-kinds and --ladder-sources go with --ladder");
  }
  // The shipped volumes: db/volumes here, else the installed kit's (share/volperf/db/volumes).
  if (o.volume_paths.empty() && !o.resume) o.volume_paths = {paths::shipped("db/volumes")};
  if (o.resume)
    for (const char* name : {"--volumes", "--configs", "--seed", "--image", "--budget-ms", "--min-reps", "--max-reps",
                             "--warmup", "--rounds", "--noise-threshold", "--quick", "--no-bench", "--split"})
      if (cmd->count(name)) o.settings_given.push_back(name);
  if (g.json) log::set_level(log::Level::Quiet);

  auto db = store::Database::open(g.db_path);
  const auto outcomes = collect::collect(db, o);

  nlohmann::json runs = nlohmann::json::array(), averages = nlohmann::json::array();
  std::string status = "complete";
  for (const auto& r : outcomes) {
    const nlohmann::json run = collect::to_json(r);
    for (const auto& a : run["averages"]) averages.push_back(a);
    runs.push_back(run);
    if (r.status != "complete") status = r.status;
  }
  if (g.json) {
    print_json({{"run_id", outcomes.empty() ? nlohmann::json() : nlohmann::json(outcomes.front().run_uuid)},
                {"status", status},
                {"runs", runs},
                {"averages", averages}});
  } else {
    Table table({"device", "volume", "mean ms", "+/- ms (95 %)", "configs", "failed"});
    for (const auto& r : outcomes)
      for (const auto& a : r.averages)
        table.add({a.device, a.volume, format_fixed(a.mean_ms, 3), format_fixed(a.spread_ms, 3),
                   std::to_string(a.configs), std::to_string(a.failed_configs)});
    table.print();
    for (const auto& r : outcomes)
      std::printf("run %s on %s: %s (%d of %d configurations)\n", r.run_uuid.c_str(), r.device.c_str(),
                  r.status.c_str(), r.configs_done, r.configs_total);
  }
  if (collect::interrupted()) {
    const auto* first = outcomes.empty() ? nullptr : &outcomes.front();
    log::warn("collection interrupted; continue it with 'volperf collect --resume " +
              (first ? first->run_uuid : std::string("latest")) + "'");
    g.exit_code = 128 + collect::interrupt_signal();  // shells report 130 for Ctrl-C
  }
}

void setup_collect(CLI::App& parent, Globals& g) {
  auto c = std::make_shared<CollectCli>();
  auto& o = c->options;
  CLI::App* cmd = parent.add_subcommand(
      "collect", "Micro-benchmarks, then time the ray caster over a volume set with a deterministic sequence "
                 "of configurations; one transaction per finished configuration");
  cmd->add_option("--device", o.device_selector, "device: P:D, index, name substring, fingerprint, or all");
  cmd->add_option("--volumes", o.volume_paths, "volume files or directories (default db/volumes)");
  cmd->add_option("--configs", o.configs, "configurations per volume")->capture_default_str();
  cmd->add_option("--seed", o.seed, "seed of the configuration sequence (same seed, same sequence)")->capture_default_str();
  cmd->add_option("--image", c->image, "image size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--budget-ms", o.budget_ms, "wall time each configuration is rendered for after warm-up")
      ->capture_default_str();
  cmd->add_option("--min-reps", o.min_reps, "timed frames per configuration at least")->capture_default_str();
  cmd->add_option("--max-reps", o.max_reps, "timed frames per configuration at most")->capture_default_str();
  cmd->add_option("--warmup", o.warmup, "untimed frames before timing")->capture_default_str();
  cmd->add_option("--rounds", o.rounds,
                  "spend each configuration's budget in this many slices, one per round over the volume's "
                  "configurations (1: each configuration in one piece)")
      ->capture_default_str();
  cmd->add_option("--noise-threshold", o.noise_threshold, "for the stored volume statistics")->capture_default_str();
  cmd->add_flag("--quick", c->quick, "8 configurations at 256x256 for 100 ms each, quick micro-benchmarks");
  cmd->add_flag("--no-bench", c->no_bench, "skip the micro-benchmarks");
  cmd->add_option("--split", o.split,
                  "also render each configuration kd-split into N parts (a power of two) and store the per-part "
                  "times and work beside the whole frame's");
  cmd->add_option("--resume", o.resume, "continue an unfinished run: its UUID, or 'latest' on this host");
  cmd->add_flag("--ladder", c->ladder,
                "also collect the size ladder: generated and resampled real volumes at every --ladder-edges, made "
                "once into --ladder-dir (collect/ladder.hpp)");
  cmd->add_option("--ladder-dir", c->ladder_options.dir, "--ladder: where the rungs are written and found again")
      ->capture_default_str();
  cmd->add_option("--ladder-edges", c->ladder_options.edges, "--ladder: voxels along the largest axis, comma-separated "
                                                             "(default 64,128,256,512,1024; 2 to 1290)")
      ->delimiter(',');
  cmd->add_option("--ladder-kinds", c->ladder_kinds, "--ladder: generated kinds, comma-separated (default "
                                                     "cloud,phantom; none for only real rungs)")
      ->delimiter(',');
  cmd->add_option("--ladder-sources", c->ladder_options.sources,
                  "--ladder: real volumes (files or folders) resampled to every edge (default: none)");
  cmd->callback([&g, c, cmd] { run_collect(g, *c, cmd); });
}

VOLPERF_COMMAND("collect", setup_collect);

}  // namespace
}  // namespace volperf::cli
