// volperf bench: micro-benchmarks per device, each result stored as soon as it is measured.
#include "bench/bench.hpp"
#include "cli/command.hpp"
#include "collect/records.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "device/discovery.hpp"
#include "device/session.hpp"
#include "store/records.hpp"

namespace volperf::cli {
namespace {

struct BenchCliOptions {
  std::string device;
  bool quick = false;
  std::vector<std::string> only;
  std::vector<int> widths;
  double array_mib = 0, budget_ms = 0;
};

std::string width_name(int width) { return width == 1 ? "float" : "float" + std::to_string(width); }

// Launch latency has no vector width; its rows are stored with width 1.
std::string width_cell(const bench::BenchResult& r) { return r.metric.starts_with("launch_") ? "-" : width_name(r.width); }

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

void print_report(const device::DeviceInfo& d, const bench::BenchReport& report, const store::RunRow& run,
                  const std::string& run_status) {
  std::printf("device %s  %s (%s, %s, %s)\nrun %s: %s\n\n", d.selector().c_str(), d.name.c_str(),
              device::to_string(d.type).c_str(), d.platform_name.c_str(), d.driver_version.c_str(), run.uuid.c_str(),
              run_status.c_str());
  Table table({"metric", "width", "median", "unit", "min", "max", "MAD", "CV %", "n", "timer", "status"});
  for (const auto& r : report.results) {
    auto cell = [&](const std::optional<double>& v, int decimals) { return v ? format_fixed(*v, decimals) : "-"; };
    std::string status = r.status;
    if (r.high_variance()) status += " (high variance)";
    if (!r.ok()) status += ": " + first_line(r.reason);
    table.add({r.metric, width_cell(r), cell(r.value, 2), r.unit, cell(r.min, 2), cell(r.max, 2), cell(r.mad, 2),
               r.cv ? format_fixed(*r.cv * 100, 1) : "-", std::to_string(r.n), r.timer, status});
  }
  table.print();
  auto figure = [](const std::optional<double>& v, const char* unit) {
    return v ? format_fixed(*v, 2) + " " + unit : std::string("not measured");
  };
  std::printf("\nbest bandwidth %s, best FP32 %s, launch latency %s\n",
              figure(report.best_bandwidth_gbs, "GB/s").c_str(), figure(report.best_fp32_gflops, "GFLOPS").c_str(),
              figure(report.launch_latency_us, "us").c_str());
}

std::string run_status(const bench::BenchReport& report) {
  const bool any_ok = std::any_of(report.results.begin(), report.results.end(), [](auto& r) { return r.ok(); });
  if (report.failed() == 0) return any_ok || report.results.empty() ? "complete" : "failed";
  return any_ok ? "partial" : "failed";
}

void run_bench(Globals& g, const BenchCliOptions& o) {
  bench::BenchOptions options;
  options.quick = o.quick;
  options.only = o.only;
  options.widths = o.widths;
  if (o.array_mib < 0 || o.budget_ms < 0) fail_usage("--array-mib and --budget-ms must not be negative");
  options.array_bytes = std::uint64_t(o.array_mib * 1048576.0);
  options.budget_s = o.budget_ms * 1e-3;
  bench::check_options(options);  // usage errors before the database is touched
  const auto devices = device::select(device::discover(), o.device);
  auto db = store::Database::open(g.db_path);

  nlohmann::json documents = nlohmann::json::array();
  for (const auto& d : devices) {
    const std::int64_t device_id = collect::upsert_device(db, d);
    store::RunStart start;
    start.kind = "bench";
    start.kernel_hash = device::kernel_source_hash();
    start.device_id = device_id;
    start.platform = d.platform_name;
    start.driver_version = d.driver_version;
    start.seed = std::int64_t(options.seed);
    start.parameters = bench::resolved_settings(options);
    const store::RunRow run = store::begin_run(db, start);
    bench::BenchReport report;
    std::string status, reason;
    try {
      device::Session session(d);
      report = bench::run_benchmarks(session, options, [&](const bench::BenchResult& r) {
        bench::store_result(db, run.run_id, device_id, r);
        log::progress("bench " + d.selector() + ": " + r.metric + " " + width_name(r.width) + " " + r.status);
        if (!r.ok()) log::verbose(r.metric + " " + width_name(r.width) + " " + r.status + ": " + r.reason);
      });
      log::progress_done();
      status = run_status(report);
      if (report.failed()) reason = std::to_string(report.failed()) + " benchmark(s) failed";
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::Database || e.kind() == ErrorKind::Usage) throw;
      status = "failed";
      reason = e.what();
      log::error("device " + d.selector() + " '" + d.name + "': " + reason);
    }
    store::finish_run(db, run.run_id, status, reason.empty() ? std::nullopt : std::optional(reason));
    if (status != "complete") g.exit_code = exit_code(ErrorKind::Runtime);
    nlohmann::json doc = bench::to_json(report);
    if (doc["device"].is_null()) doc["device"] = device::to_json(d);
    doc["run"] = {{"uuid", run.uuid}, {"status", status}, {"reason", reason}, {"db", g.db_path}};
    if (!g.json) print_report(d, report, run, status + (reason.empty() ? "" : " (" + first_line(reason) + ")"));
    documents.push_back(std::move(doc));
  }
  if (g.json) print_json(documents.size() == 1 ? documents[0] : nlohmann::json{{"devices", documents}});
}

void setup_bench(CLI::App& parent, Globals& g) {
  auto o = std::make_shared<BenchCliOptions>();
  CLI::App* cmd = parent.add_subcommand("bench", "Measure bandwidth, FP32 FLOPS and launch latency per device");
  cmd->add_option("--device", o->device, "device selector: P:D, index, fingerprint prefix, name substring or 'all'");
  cmd->add_flag("--quick", o->quick, "smaller arrays, fewer widths and shorter batches (under 5 s on a CPU)");
  cmd->add_option("--only", o->only, "run only these benchmarks (e.g. bandwidth_read fp32_mad launch_latency)");
  cmd->add_option("--widths", o->widths, "vector widths (default 1 2 4 8 16; quick 1 4 16)");
  cmd->add_option("--array-mib", o->array_mib, "MiB per bandwidth array (default 256, quick 128)");
  cmd->add_option("--budget-ms", o->budget_ms, "timed batch per benchmark in ms (default 250, quick 40)");
  cmd->callback([&g, o] { run_bench(g, *o); });
}

VOLPERF_COMMAND("bench", setup_bench);

}  // namespace
}  // namespace volperf::cli
