// volperf export: the database's contents as CSV or JSON for analysis elsewhere.
#include <charconv>
#include <cstdio>

#include "cli/command.hpp"
#include "collect/collector.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/output.hpp"
#include "store/database.hpp"
#include "store/export.hpp"
#include "store/runs.hpp"

namespace volperf::cli {
namespace {

// A number as `text` says it (SQLite's 15 significant digits, or printf's) when that reads back as the same
// double, else the shortest text that does: the CSV then holds exactly what the JSON export holds.
std::string exact_number(double v, std::string text) {
  if (csv::parse_double(text) == v) return text;
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return exact_number(v, buf);
}

// One CSV cell of the current row: NULL is an empty cell, a REAL the exact number, the rest SQLite's text.
std::string csv_cell(const store::Statement& s, int c) {
  const int type = sqlite3_column_type(s.handle(), c);  // before any accessor converts the value
  if (type == SQLITE_NULL) return "";
  if (type != SQLITE_FLOAT) return s.text(c);
  const double v = s.real(c);
  return exact_number(v, s.text(c));
}

struct ExportOptions {
  std::string format = "csv";
  std::string what = "averages";
  std::string out;
};

// The 95 % half-width collect prints with each average, by (run UUID, volume hash): the same computation
// (collect::run_averages), so the export and the collection's own table agree.
std::map<std::pair<std::string, std::string>, double> average_spreads(const store::Database& db) {
  std::map<std::pair<std::string, std::string>, double> out;
  for (const auto& [run_id, uuid] : store::collect_runs(db))
    for (const auto& a : collect::run_averages(db, run_id)) out[{uuid, a.volume_hash}] = a.spread_ms;
  return out;
}

void run_export(const Globals& g, ExportOptions o, bool format_given) {
  // --json asks for JSON like everywhere else; with an explicit --format csv it is a contradiction.
  if (g.json && format_given && o.format != "json") fail_usage("--json and --format csv exclude each other");
  if (g.json) o.format = "json";
  auto db = store::Database::open(g.db_path, {.create = false, .read_only = true});
  store::Statement s = store::export_query(db, o.what);
  // averages get one computed column after the query's: spread_ms (null where the run has no such volume).
  const bool spread = o.what == "averages";
  const auto spreads = spread ? average_spreads(db) : std::map<std::pair<std::string, std::string>, double>{};
  auto spread_of = [&]() -> std::optional<double> {
    const auto it = spreads.find({s.text(0), s.text(8)});  // run, volume_hash
    return it == spreads.end() ? std::nullopt : std::optional<double>(it->second);
  };
  std::string text;
  if (o.format == "csv") {
    std::vector<std::string> header;
    for (int c = 0; c < s.column_count(); ++c) header.push_back(s.column_name(c));
    if (spread) header.push_back("spread_ms");
    text = csv::line(header);
    while (s.step()) {
      std::vector<std::string> row;
      for (int c = 0; c < s.column_count(); ++c) row.push_back(csv_cell(s, c));
      if (spread) row.push_back(spread_of() ? format_number(*spread_of()) : "");
      text += csv::line(row);
    }
  } else {
    nlohmann::json rows = nlohmann::json::array();
    while (s.step()) {
      nlohmann::json row = nlohmann::json::object();
      for (int c = 0; c < s.column_count(); ++c) {
        const int type = sqlite3_column_type(s.handle(), c);
        auto& cell = row[s.column_name(c)];
        if (type == SQLITE_INTEGER) cell = s.int64(c);
        else if (type == SQLITE_FLOAT) cell = s.real(c);
        else if (type == SQLITE_NULL) cell = nullptr;
        else cell = s.text(c);
      }
      if (spread) row["spread_ms"] = spread_of() ? nlohmann::json(*spread_of()) : nlohmann::json(nullptr);
      rows.push_back(std::move(row));
    }
    text = nlohmann::json{{"schema_version", json_schema_version}, {"what", o.what}, {"rows", rows}}.dump(2) + "\n";
  }
  if (o.out.empty()) {
    std::fputs(text.c_str(), stdout);
    return;
  }
  output::write_file(o.out, text);
}

void setup_export(CLI::App& parent, Globals& g) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = parent.add_subcommand("export", "Write averages, configurations, samples, devices, measurements, "
                                                  "runs or external timings as CSV or JSON");
  cmd->add_option("--format", o->format, "csv or json (--json: json)")->check(CLI::IsMember({"csv", "json"}))->capture_default_str();
  const std::vector<std::string> names = store::export_names();
  cmd->add_option("--what", o->what, "what to export")->check(CLI::IsMember(names))->capture_default_str();
  cmd->add_option("--out", o->out, "file to write (default stdout)");
  cmd->callback([&g, o, cmd] { run_export(g, *o, cmd->count("--format") > 0); });
}

VOLPERF_COMMAND("export", setup_export);

}  // namespace
}  // namespace volperf::cli
