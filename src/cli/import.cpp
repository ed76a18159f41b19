// volperf import: external device specifications and timings into the database, all or nothing.
#include <filesystem>

#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "store/external.hpp"

namespace volperf::cli {
namespace {

struct ImportOptions {
  std::string devices, timings, source, description, format = "plain";
  bool replace = false;
};

void run_import(const Globals& g, const ImportOptions& o) {
  const auto format = o.format == "aiwc" ? store::TimingFormat::Aiwc : store::TimingFormat::Plain;
  // Everything is read and checked before the database is opened, so bad input never touches it.
  store::ExternalData data = store::read_external(o.devices, o.timings, format);
  data.source = !o.source.empty() ? o.source
                : format == store::TimingFormat::Aiwc ? "aiwc"
                                                      : std::filesystem::path(o.timings).stem().string();
  data.description = o.description;
  if (data.description.empty() && format == store::TimingFormat::Aiwc)
    data.description = "AIWC / Extended OpenDwarfs OpenCL kernel times (Johnston & Milthorpe, HPCS 2018; MIT); "
                       "time_ms holds kernel_time as recorded by the source";
  for (const auto& w : data.warnings) log::warn(w);

  auto db = store::Database::open(g.db_path);
  const auto counts = store::write_external(db, data, o.replace);
  if (g.json) {
    print_json({{"source", data.source},
                {"devices_added", counts.devices_added},
                {"devices_updated", counts.devices_updated},
                {"timings", counts.timings},
                {"warnings", data.warnings}});
    return;
  }
  std::printf("imported %d timings of %d devices (%d new, %d updated) as source '%s' into %s\n", counts.timings,
              counts.devices_added + counts.devices_updated, counts.devices_added, counts.devices_updated,
              data.source.c_str(), g.db_path.c_str());
}

void setup_import(CLI::App& parent, Globals& g) {
  auto o = std::make_shared<ImportOptions>();
  CLI::App* cmd = parent.add_subcommand("import", "Import external device specifications and timings (all or nothing)");
  cmd->add_option("--devices", o->devices,
                  "DEVICES.csv: device,vendor,name,device_type,stream_processors,bandwidth_gbs,boost_clock_mhz,"
                  "fp32_gflops[,architecture,vram_gb,price_usd]")
      ->required();
  cmd->add_option("--timings", o->timings, "TIMINGS.csv: device,workload,time_ms[,workload_bytes]")->required();
  cmd->add_option("--source", o->source, "name the import is kept under (default: aiwc, or the timings file name)");
  cmd->add_option("--description", o->description, "free text stored with the source");
  cmd->add_option("--format", o->format,
                  "plain (the columns above; a timing of an unknown device is an error) or aiwc (the AIWC kernel "
                  "table; timings of devices without a spec row are skipped with a warning)")
      ->check(CLI::IsMember({"plain", "aiwc"}))
      ->capture_default_str();
  cmd->add_flag("--replace", o->replace, "replace the timings of an already imported source of the same name");
  cmd->callback([&g, o] { run_import(g, *o); });
}

VOLPERF_COMMAND("import", setup_import);

}  // namespace
}  // namespace volperf::cli
