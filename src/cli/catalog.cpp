// volperf catalog: the GPUs the planner can recommend, with their vendor figures and sources.
#include <cmath>
#include <sstream>

#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/util.hpp"
#include "plan/catalog.hpp"

namespace volperf::cli {
namespace {

struct CatalogOptions {
  std::string search;
  std::string vendor;
  std::string catalog_path;
};

// Every whitespace-separated word of `search` must occur in the vendor, name or architecture.
bool matches(const plan::CatalogGpu& gpu, const std::string& search) {
  const std::string haystack = gpu.vendor + " " + gpu.name + " " + gpu.architecture;
  std::istringstream words(search);
  for (std::string word; words >> word;)
    if (!util::contains_icase(haystack, word)) return false;
  return true;
}

nlohmann::json to_json(const plan::CatalogGpu& g) {
  return {{"vendor", g.vendor},
          {"name", g.name},
          {"architecture", g.architecture},
          {"segment", g.segment},
          {"stream_processors", g.stream_processors},
          {"boost_clock_mhz", g.boost_clock_mhz},
          {"bandwidth_gbs", g.bandwidth_gbs},
          {"fp32_gflops", g.fp32_gflops},
          {"fp32_rule_gflops", plan::fp32_rule_gflops(g)},
          {"vram_gb", g.vram_gb},
          {"price_usd", g.price_usd ? nlohmann::json(*g.price_usd) : nlohmann::json()},
          {"release_date", g.release_date},
          {"spec_source", g.spec_source},
          {"price_source", g.price_source.empty() ? nlohmann::json() : nlohmann::json(g.price_source)},
          {"flags", plan::all_flags(g)},
          {"notes", g.notes}};
}

void run_catalog(const Globals& g, const CatalogOptions& o) {
  std::string vendor;
  for (const char* v : {"NVIDIA", "AMD", "Intel"})
    if (!o.vendor.empty() && util::to_lower(o.vendor) == util::to_lower(v)) vendor = v;
  if (!o.vendor.empty() && vendor.empty()) fail_usage("--vendor: '" + o.vendor + "' is not one of NVIDIA, AMD, Intel");

  const auto path = o.catalog_path.empty() ? std::nullopt : std::optional<std::string>(o.catalog_path);
  const auto gpus = plan::load_catalog(path);
  nlohmann::json list = nlohmann::json::array();
  Table table({"vendor", "name", "architecture", "segment", "SPs", "boost MHz", "GB/s", "FP32 GFLOPS", "VRAM GB",
               "price USD", "released", "flags"});
  for (const auto& gpu : gpus) {
    if ((!vendor.empty() && gpu.vendor != vendor) || !matches(gpu, o.search)) continue;
    list.push_back(to_json(gpu));
    table.add({gpu.vendor, gpu.name, gpu.architecture, gpu.segment, std::to_string(gpu.stream_processors),
               format_fixed(gpu.boost_clock_mhz, 0), format_fixed(gpu.bandwidth_gbs, 1),
               format_fixed(gpu.fp32_gflops, 0), format_fixed(gpu.vram_gb, gpu.vram_gb == std::floor(gpu.vram_gb) ? 0 : 2),
               gpu.price_usd ? format_fixed(*gpu.price_usd, 0) : "-", gpu.release_date,
               util::join(plan::all_flags(gpu), ",")});
  }
  const std::string source = path ? *path : "embedded";
  if (g.json) {
    print_json({{"source", source}, {"count", list.size()}, {"gpus", list}});
    return;
  }
  if (table.empty())
    log::warn("no GPU in the catalog matches" + (o.search.empty() ? "" : " '" + o.search + "'") +
              (vendor.empty() ? "" : " from " + vendor));
  else
    table.print();
  log::info(std::to_string(list.size()) + " of " + std::to_string(gpus.size()) + " GPUs from the " +
            (path ? "catalog " + *path : "embedded catalog (" + std::string(plan::embedded_catalog) + ")"));
}

void setup_catalog(CLI::App& parent, Globals& g) {
  auto opts = std::make_shared<CatalogOptions>();
  CLI::App* cmd = parent.add_subcommand("catalog", "List the GPU catalog the planner recommends from");
  cmd->add_option("--search", opts->search, "words that must all occur in vendor, name or architecture");
  cmd->add_option("--vendor", opts->vendor, "only this vendor: NVIDIA, AMD or Intel");
  cmd->add_option("--catalog", opts->catalog_path, "a catalog CSV file with the same columns instead of the built-in one");
  cmd->callback([&g, opts] { run_catalog(g, *opts); });
}

VOLPERF_COMMAND("catalog", setup_catalog);

}  // namespace
}  // namespace volperf::cli
