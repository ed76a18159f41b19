// Every `volperf export --what` kind, written as CSV and read back with the project's CSV reader, holds the
// same fields as the JSON export of the same rows: text with commas, quotes, line breaks and surrounding
// blanks included, and every REAL to the bit (the JSON keeps doubles exactly).
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <regex>
#include <sstream>
#include <set>

#include "core/csv.hpp"
#include "plan_support.hpp"
#include "support.hpp"

using nlohmann::json;
using volperf::test::run_volperf;

namespace {

// Leading blank, comma, doubled quote, CRLF, trailing tab: each breaks a different quoting rule.
const std::string tricky = " a, \"b\"\r\nc\t";
// Only surrounding blanks: unquoted, the reader would trim them.
const std::string padded = "  padded\t";

// One collect run on one device over one volume, with a measurement, samples, a split frame and an imported
// timing, whose text columns hold `tricky` or `padded` (the device name, in every kind) and whose REAL
// columns need all 17 digits.
std::string tricky_db(const volperf::test::TempDir& dir) {
  const std::string path = dir.file("t.sqlite");
  auto db = volperf::store::Database::open(path);
  volperf::test::insert_collection(db, {{"dev", "Vendor", "gpu", 30.0 / 7, 32, 3000, 24e9}}, {{"vol", "", 32, 32, 32}},
                                   [](std::size_t, std::size_t) { return 40.0 / 3; }, 256, 256);
  db.prepare("UPDATE device SET name = ?, vendor = ?, vendor_bandwidth_gbs = 1e3 / 3, vendor_fp32_gflops = 1e4 / 7")
      .bind_all(padded, tricky + "vendor")
      .run();
  db.prepare("UPDATE volume SET name = ?").bind_all(tricky + "vol").run();
  db.prepare("UPDATE run SET host = ?, status_reason = ?").bind_all(tricky + "host", tricky + "reason").run();
  db.prepare("UPDATE configuration SET params = json_object('note', ?, 'step', 0.1)").bind_all(tricky).run();
  db.exec("UPDATE config_result SET mad_ms = median_ms / 9, mean_ms = median_ms / 3, min_ms = NULL");
  db.prepare("UPDATE config_result SET reason = ? WHERE seq = 1").bind_all(tricky + "failed").run();
  db.exec("INSERT INTO sample (result_id, idx, ms, outlier) SELECT result_id, 0, median_ms / 7, 0 FROM config_result");
  db.exec("INSERT INTO sample (result_id, idx, ms, outlier) SELECT result_id, 1, median_ms / 11, 1 FROM config_result");
  db.prepare("UPDATE device_measurement SET reason = ?, mad = value / 13").bind_all(tricky + "measured").run();
  // A split frame of the first configuration in two parts (schema 13), as `collect --split 2` stores one.
  db.exec("INSERT INTO split_result (result_id, parts, ghost_margin, n, composite_ms, slowest_part, slowest_ms, "
          "mean_part_ms, frame_ms, image_rmse) SELECT result_id, 2, 1, 3, 1.0 / 3, 1, 2.0 / 3, 0.5, 1.0, 1e-4 / 3 "
          "FROM config_result WHERE seq = 0");
  for (int part = 0; part < 2; ++part)
    db.prepare("INSERT INTO split_part (split_id, part, lo_x, lo_y, lo_z, hi_x, hi_y, hi_z, voxels, bytes, kernel_ms, "
               "rays, samples, bricks_visited, working_set_bytes) SELECT split_id, ?1, 16 * ?1, 0, 0, 16 + 15 * ?1, "
               "31, 31, 17 * 32 * 32, 17 * 32 * 32, (1.0 + ?1) / 7, 100.0 / 3, 1000.0 / 3, 10.5, 4096 FROM split_result")
        .bind_all(part)
        .run();
  db.prepare("INSERT INTO external_source (name, imported_at) VALUES (?, 'now')").bind_all(tricky + "source").run();
  db.prepare("INSERT INTO external_timing (source_id, device_id, workload, workload_bytes, time_ms) "
             "SELECT source_id, device_id, ?, 4096, 2.0 / 3 FROM external_source, device")
      .bind_all(tricky + "workload")
      .run();
  return path;
}

// The kinds `export --help` offers for --what ({averages,configs,...}), so a new kind is covered or fails here.
std::vector<std::string> export_kinds() {
  const auto help = run_volperf("export --help");
  REQUIRE(help.exit_code == 0);
  std::smatch m;
  const std::string& text = help.out;
  REQUIRE(std::regex_search(text, m, std::regex(R"(--what[^\n{]*\{([a-z,]+)\})")));
  std::vector<std::string> kinds;
  std::stringstream s(m[1].str());
  for (std::string k; std::getline(s, k, ',');) kinds.push_back(k);
  return kinds;
}

}  // namespace

TEST_CASE("every export kind reads back from CSV field by field as its JSON export says", "[cli][export]") {
  volperf::test::TempDir dir;
  const std::string db = tricky_db(dir);
  const auto kinds = export_kinds();
  CHECK(kinds.size() == 8);  // averages, configs, devices, external, measurements, runs, samples, splits
  for (const auto& kind : kinds) {
    INFO("export --what " << kind);
    const std::string file = dir.file(kind + ".csv");
    const auto written = run_volperf("--db " + db + " export --what " + kind + " --out " + file);
    INFO(written.err);
    REQUIRE(written.exit_code == 0);
    const auto doc = run_volperf("--db " + db + " --json export --what " + kind);
    REQUIRE(doc.exit_code == 0);
    const json rows = json::parse(doc.out)["rows"];
    const auto table = volperf::csv::Table::read(file);
    REQUIRE(rows.size() > 0);
    REQUIRE(table.size() == rows.size());
    CHECK(std::set<std::string>(table.header().begin(), table.header().end()).size() == rows[0].size());
    int tricky_cells = 0, padded_cells = 0, reals = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (std::size_t c = 0; c < table.header().size(); ++c) {
        const std::string& name = table.header()[c];
        const std::string& cell = table.rows()[i].cells[c];
        INFO("row " << i << ", column " << name << ": '" << cell << "'");
        REQUIRE(rows[i].contains(name));
        const json& value = rows[i][name];
        if (value.is_null()) {
          CHECK(cell.empty());
        } else if (value.is_string()) {
          CHECK(cell == value.get<std::string>());
          tricky_cells += cell.find(tricky) != std::string::npos || cell.find(json(tricky).dump()) != std::string::npos;
          padded_cells += cell == padded;
        } else if (value.is_number_float()) {
          const auto read = volperf::csv::parse_double(cell);
          REQUIRE(read.has_value());
          CHECK(*read == value.get<double>());  // exactly: no digit lost
          ++reals;
        } else {
          CHECK(cell == value.dump());
        }
      }
    }
    CHECK(tricky_cells > 0);  // the cases this test is about occur in every kind
    CHECK(padded_cells > 0);
    if (kind != "runs") CHECK(reals > 0);  // runs has no REAL column
  }
}

TEST_CASE("csv::line quotes what the reader would change and nothing else", "[model]") {
  CHECK(volperf::csv::line({"plain", "1.5", ""}) == "plain,1.5,\n");
  CHECK(volperf::csv::line({"a,b", "say \"x\"", " lead", "trail\t", "two\nlines", "cr\r"}) ==
        "\"a,b\",\"say \"\"x\"\"\",\" lead\",\"trail\t\",\"two\nlines\",\"cr\r\"\n");
}
