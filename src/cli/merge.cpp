// volperf merge OTHER.sqlite...: bring the runs of other machines into this database.
#include "cli/command.hpp"
#include "core/log.hpp"
#include "store/merge.hpp"

namespace volperf::cli {
namespace {

void run_merge(const Globals& g, const std::vector<std::string>& sources) {
  auto db = store::Database::open(g.db_path);
  const auto counts = store::merge_databases(db, sources);
  nlohmann::json merged = nlohmann::json::array();
  Table table({"source", "devices", "volumes", "runs", "skipped runs", "measurements", "configs", "samples",
               "external timings"});
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const auto& c = counts[i];
    auto n = [&](const char* t) { return c.added.count(t) ? c.added.at(t) : 0; };
    merged.push_back({{"source", sources[i]}, {"added", c.added}, {"runs_skipped", c.runs_skipped}});
    table.add({sources[i], std::to_string(n("device")), std::to_string(n("volume")), std::to_string(n("run")),
               std::to_string(c.runs_skipped), std::to_string(n("device_measurement")),
               std::to_string(n("config_result")), std::to_string(n("sample")), std::to_string(n("external_timing"))});
  }
  if (g.json)
    print_json({{"target", g.db_path}, {"merged", merged}});
  else
    table.print();
}

void setup_merge(CLI::App& parent, Globals& g) {
  auto sources = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = parent.add_subcommand(
      "merge", "Merge databases of other machines into --db (idempotent; keyed by UUIDs and fingerprints)");
  cmd->add_option("sources", *sources, "databases to merge from (opened read-only)")->required()->check(CLI::ExistingFile);
  cmd->callback([&g, sources] { run_merge(g, *sources); });
}

VOLPERF_COMMAND("merge", setup_merge);

}  // namespace
}  // namespace volperf::cli
