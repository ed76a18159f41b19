#include "store/external.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/util.hpp"

namespace volperf::store {
namespace {

std::string in_quotes(const std::string& v) { return "'" + v + "'"; }

double positive(const csv::Table& t, const csv::Row& row, std::size_t column) {
  const double v = t.number(row, column);
  if (!(v > 0)) t.fail(row, column, in_quotes(row.cells[column]) + " is not positive");
  return v;
}

std::int64_t positive_integer(const csv::Table& t, const csv::Row& row, std::size_t column) {
  const std::int64_t v = t.integer(row, column);
  if (v <= 0) t.fail(row, column, in_quotes(row.cells[column]) + " is not positive");
  return v;
}

std::optional<double> optional_positive(const csv::Table& t, const csv::Row& row, std::optional<std::size_t> c) {
  if (!c || row.cells[*c].empty()) return std::nullopt;
  return positive(t, row, *c);
}

nlohmann::json file_entry(const std::string& path, std::size_t rows) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return {{"path", path}, {"fnv1a64", util::hex64(util::fnv1a64(s.str()))}, {"rows", rows}};
}

std::vector<ExternalDevice> read_devices(const csv::Table& t, std::map<std::string, long>& line_of) {
  const std::size_t key = t.require("device"), vendor = t.require("vendor"), name = t.require("name"),
                    type = t.require("device_type"), sp = t.require("stream_processors"),
                    bw = t.require("bandwidth_gbs"), clock = t.require("boost_clock_mhz"),
                    flops = t.require("fp32_gflops");
  const auto arch = t.find("architecture"), vram = t.find("vram_gb"), price = t.find("price_usd");
  std::vector<ExternalDevice> out;
  std::map<std::string, std::pair<std::string, long>> by_lower;  // ids that differ only in case are one device to a reader
  for (const auto& row : t.rows()) {
    ExternalDevice d;
    d.key = t.nonempty(row, key);
    if (auto [it, fresh] = line_of.emplace(d.key, row.line); !fresh)
      t.fail(row, key, "duplicate device " + in_quotes(d.key) + " (first defined on line " + std::to_string(it->second) + ")");
    if (auto [it, fresh] = by_lower.emplace(util::to_lower(d.key), std::pair(d.key, row.line)); !fresh)
      t.fail(row, key, "device " + in_quotes(d.key) + " differs from " + in_quotes(it->second.first) + " (line " +
                           std::to_string(it->second.second) + ") only in case; give each device one spelling");
    d.vendor = t.nonempty(row, vendor);
    d.name = t.nonempty(row, name);
    d.device_type = t.nonempty(row, type);
    if (d.device_type != "gpu" && d.device_type != "cpu" && d.device_type != "accelerator" && d.device_type != "other")
      t.fail(row, type, in_quotes(d.device_type) + " is not one of gpu, cpu, accelerator, other");
    d.stream_processors = positive_integer(t, row, sp);
    d.bandwidth_gbs = positive(t, row, bw);
    d.boost_clock_mhz = positive_integer(t, row, clock);
    d.fp32_gflops = positive(t, row, flops);
    if (arch && !row.cells[*arch].empty()) d.architecture = row.cells[*arch];
    d.vram_gb = optional_positive(t, row, vram);
    d.price_usd = optional_positive(t, row, price);
    out.push_back(std::move(d));
  }
  return out;
}

struct TimingColumns {
  std::size_t device = 0, time = 0;
  std::vector<std::size_t> workload;  // joined with '/'
  std::optional<std::size_t> bytes;
};

TimingColumns timing_columns(const csv::Table& t, TimingFormat format) {
  TimingColumns c;
  c.device = t.require("device");
  if (format == TimingFormat::Aiwc) {
    c.workload = {t.require("application"), t.require("kernel"), t.require("size")};
    c.time = t.require("kernel_time");
    c.bytes = t.require("total_memory_footprint_bytes");
  } else {
    c.workload = {t.require("workload")};
    c.time = t.require("time_ms");
    c.bytes = t.find("workload_bytes");
  }
  return c;
}

}  // namespace

std::string import_fingerprint(const std::string& source, const std::string& device_key) {
  return "import:" + source + ":" + device_key;
}

ExternalData read_external(const std::string& devices_csv, const std::string& timings_csv, TimingFormat format) {
  ExternalData data;
  const auto devices = csv::Table::read(devices_csv);
  std::map<std::string, long> device_line;
  data.devices = read_devices(devices, device_line);

  const auto timings = csv::Table::read(timings_csv);
  const TimingColumns c = timing_columns(timings, format);
  std::map<std::pair<std::string, std::string>, long> seen;
  std::map<std::string, int> skipped;
  for (const auto& row : timings.rows()) {
    ExternalTiming x;
    x.device = timings.nonempty(row, c.device);
    if (!device_line.count(x.device)) {
      if (format == TimingFormat::Aiwc) {
        ++skipped[x.device];
        continue;
      }
      timings.fail(row, c.device, in_quotes(x.device) + " has no row in " + devices_csv);
    }
    for (std::size_t k = 0; k < c.workload.size(); ++k)
      x.workload += (k ? "/" : "") + timings.nonempty(row, c.workload[k]);
    x.time_ms = positive(timings, row, c.time);
    if (c.bytes && !row.cells[*c.bytes].empty()) x.workload_bytes = positive_integer(timings, row, *c.bytes);
    if (auto [it, fresh] = seen.emplace(std::pair(x.device, x.workload), row.line); !fresh)
      timings.fail(row, c.workload.back(), "a second timing of workload " + in_quotes(x.workload) + " on device " +
                                               in_quotes(x.device) + " (first on line " + std::to_string(it->second) + ")");
    data.timings.push_back(std::move(x));
  }
  if (data.timings.empty())
    fail_input(timings_csv, skipped.empty() ? "no timings: the file has a header but no data rows; nothing was imported"
                                            : "no timings of a device in " + devices_csv + "; nothing was imported");
  for (const auto& [device, n] : skipped)
    data.warnings.push_back(timings_csv + ": skipped " + std::to_string(n) + " timings of device '" + device +
                            "', which has no row in " + devices_csv);
  data.files.push_back(file_entry(devices_csv, devices.size()));
  data.files.push_back(file_entry(timings_csv, timings.size()));
  return data;
}

ImportCounts write_external(const Database& db, const ExternalData& data, bool replace) {
  ImportCounts counts;
  Transaction tx(db);
  std::optional<std::int64_t> previous;
  {
    auto existing = db.prepare("SELECT source_id, imported_at FROM external_source WHERE name = ?");
    existing.bind_all(data.source);
    if (existing.step()) {
      if (!replace)
        throw Error(ErrorKind::Input, db.path() + ": source '" + data.source + "' was already imported at " +
                                          existing.text(1) + "; pass --replace to replace it or --source to rename");
      previous = existing.int64(0);
    }
  }
  if (previous) db.prepare("DELETE FROM external_source WHERE source_id = ?").bind_all(*previous).run();
  db.prepare("INSERT INTO external_source (name, description, files, imported_at) VALUES (?, ?, ?, ?)")
      .bind_all(data.source, data.description, data.files.dump(), util::utc_now_iso8601())
      .run();
  const std::int64_t source_id = db.last_insert_id();

  std::map<std::string, std::int64_t> device_id;
  for (const auto& d : data.devices) {
    const std::string fingerprint = import_fingerprint(data.source, d.key);
    const bool update = [&] {
      auto known = db.prepare("SELECT 1 FROM device WHERE fingerprint = ?");
      known.bind_all(fingerprint);
      return known.step();
    }();
    auto s = db.prepare(R"(
      INSERT INTO device (fingerprint, fingerprint_rule, origin, vendor, name, device_type, architecture,
                          stream_processors, stream_processor_rule, max_clock_mhz, vendor_bandwidth_gbs,
                          vendor_fp32_gflops, vram_gb, price_usd, first_seen)
      VALUES (?, 'import', 'import', ?, ?, ?, ?, ?, 'import', ?, ?, ?, ?, ?, ?)
      ON CONFLICT (fingerprint) DO UPDATE SET
        vendor = excluded.vendor, name = excluded.name, device_type = excluded.device_type,
        architecture = excluded.architecture, stream_processors = excluded.stream_processors,
        max_clock_mhz = excluded.max_clock_mhz, vendor_bandwidth_gbs = excluded.vendor_bandwidth_gbs,
        vendor_fp32_gflops = excluded.vendor_fp32_gflops, vram_gb = excluded.vram_gb, price_usd = excluded.price_usd
      RETURNING device_id)");
    s.bind_all(fingerprint, d.vendor, d.name, d.device_type, d.architecture, d.stream_processors, d.boost_clock_mhz,
               d.bandwidth_gbs, d.fp32_gflops, d.vram_gb, d.price_usd, util::utc_now_iso8601());
    s.step();
    device_id[d.key] = s.int64(0);
    ++(update ? counts.devices_updated : counts.devices_added);
  }
  auto insert = db.prepare(
      "INSERT INTO external_timing (source_id, device_id, workload, workload_bytes, time_ms) VALUES (?, ?, ?, ?, ?)");
  for (const auto& t : data.timings) {
    insert.reset();
    insert.bind_all(source_id, device_id.at(t.device), t.workload, t.workload_bytes, t.time_ms);
    insert.run();
    ++counts.timings;
  }
  tx.commit();
  return counts;
}

}  // namespace volperf::store
