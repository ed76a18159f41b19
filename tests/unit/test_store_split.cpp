// Split frames in the store (schema 13): written and read back through store/splits.hpp, written by a real
// `collect --split`, kept by the migration of an older database, and carried by merge.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "store/database.hpp"
#include "store/merge.hpp"
#include "store/splits.hpp"
#include "merge_support.hpp"
#include "plan_support.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"

using namespace volperf;

namespace {

// A split of each stored result of `db`, with values that differ per result.
void add_splits(const store::Database& db) {
  auto s = db.prepare("SELECT run_id, volume_id, seq FROM config_result ORDER BY result_id");
  std::vector<store::SplitResult> rows;
  while (s.step()) {
    store::SplitResult r;
    r.run_id = s.int64(0);
    r.volume_id = s.int64(1);
    r.seq = int(s.int64(2));
    r.parts = 2;
    r.ghost_margin = 1;
    r.n = 4;
    r.composite_ms = 0.25 + r.seq;
    r.slowest_part = 1;
    r.slowest_ms = 3.5;
    r.mean_part_ms = 2.5;
    r.frame_ms = 3.75 + r.seq;
    r.image_rmse = 1e-4;
    for (int p = 0; p < 2; ++p) {
      store::SplitPartRow part;
      part.part = p;
      part.lo = {p * 32, 0, 0};
      part.hi = {p * 32 + 32, 63, 63};
      part.voxels = 33 * 64 * 64;
      part.bytes = 2 * part.voxels + 8;
      part.kernel_ms = 1.5 + 2 * p;
      part.rays = 1000.0 + p;
      part.samples = 5e4 * (p + 1);
      part.bricks_visited = 77;
      if (p == 0) part.working_set_bytes = 4096;  // the other stays NULL (ESS off)
      r.part.push_back(part);
    }
    rows.push_back(r);
  }
  store::Transaction tx(db);
  for (const auto& r : rows) store::insert_split_result(db, r);
  tx.commit();
}

void check_same(const std::vector<store::SplitResult>& a, const std::vector<store::SplitResult>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].run_uuid == b[i].run_uuid);
    CHECK(a[i].volume_hash == b[i].volume_hash);
    CHECK(a[i].seq == b[i].seq);
    CHECK(a[i].frame_ms == b[i].frame_ms);
    REQUIRE(a[i].part.size() == b[i].part.size());
    for (std::size_t p = 0; p < a[i].part.size(); ++p) {
      CHECK(a[i].part[p].kernel_ms == b[i].part[p].kernel_ms);
      CHECK(a[i].part[p].hi == b[i].part[p].hi);
      CHECK(a[i].part[p].working_set_bytes == b[i].part[p].working_set_bytes);
    }
  }
}

// A real `collect --split 2` of `volumes` (" a.nhdr b.nhdr") at 24x24, as quick as the collector allows.
void collect_split_2(const std::string& db, const std::string& volumes, int configs) {
  const auto r = test::run_volperf("--db " + db + " collect --volumes" + volumes + " --configs " + std::to_string(configs) +
                                   " --image 24x24 --budget-ms 0 --min-reps 2 --max-reps 2 --rounds 1 --warmup 0"
                                   " --no-bench --split 2");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
}

}  // namespace

TEST_CASE("split rows: written and read back field for field, a split of no stored result is refused", "[store][split]") {
  test::TempDir dir;
  auto db = store::Database::open(dir.file("split.sqlite"));
  test::insert_collection(db, {{"gpu-a"}}, {{"a"}}, [](std::size_t, std::size_t) { return 10.0; });
  add_splits(db);
  const auto read = store::split_results(db);
  REQUIRE(read.size() == 2);
  const auto& r = read[1];
  CHECK(r.seq == 1);
  CHECK(r.run_uuid == "run-gpu-a");
  CHECK(r.volume_hash == "hash-a");
  CHECK(r.config_hash == "c2");
  CHECK(r.parts == 2);
  CHECK(r.ghost_margin == 1);
  CHECK(r.n == 4);
  CHECK(r.composite_ms == 1.25);
  CHECK(r.slowest_part == 1);
  CHECK(r.slowest_ms == 3.5);
  CHECK(r.mean_part_ms == 2.5);
  CHECK(r.frame_ms == 4.75);
  CHECK(r.image_rmse == std::optional<double>(1e-4));
  CHECK(r.unsplit_ms == std::optional<double>(11.0));
  REQUIRE(r.part.size() == 2);
  CHECK(r.part[1].lo == std::array<std::int64_t, 3>{32, 0, 0});
  CHECK(r.part[1].hi == std::array<std::int64_t, 3>{64, 63, 63});
  CHECK(r.part[1].voxels == 33 * 64 * 64);
  CHECK(r.part[1].bytes == 2 * 33 * 64 * 64 + 8);
  CHECK(r.part[1].kernel_ms == 3.5);
  CHECK(r.part[1].rays == std::optional<double>(1001));
  CHECK(r.part[1].samples == std::optional<double>(1e5));
  CHECK(r.part[0].working_set_bytes == std::optional<double>(4096));
  CHECK_FALSE(r.part[1].working_set_bytes.has_value());

  store::SplitResult orphan = read[0];
  orphan.seq = 9;
  CHECK_THROWS_AS(store::insert_split_result(db, orphan), Error);
  CHECK(store::check(db).problems.empty());
}

TEST_CASE("split rows: an old database migrates to schema 13 keeping its rows", "[store][split]") {
  test::TempDir dir;
  const std::string path = dir.file("old.sqlite");
  {
    auto db = store::Database::open(path);
    test::insert_collection(db, {{"gpu-a"}, {"gpu-b"}}, {{"a"}}, [](std::size_t d, std::size_t) { return 10.0 + d; });
    // What a database written before schema 13 looks like: no split tables (nor schema 14's column, nor schema
    // 15's pass cache), version 12.
    for (const char* table : {"file_pass", "brick_summary", "work_estimate"}) db.exec(std::string("DROP TABLE ") + table);
    db.exec("DROP TABLE split_part");
    db.exec("DROP TABLE split_result");
    db.exec("ALTER TABLE config_result DROP COLUMN tf_path");
    db.exec("PRAGMA user_version = 12");
  }
  auto db = store::Database::open(path);
  CHECK(db.schema_version() == store::latest_schema_version());
  CHECK(db.scalar_int("SELECT count(*) FROM config_result") == 4);
  CHECK(db.scalar_int("SELECT count(*) FROM run") == 2);
  CHECK(store::split_results(db).empty());
  add_splits(db);
  CHECK(store::split_results(db).size() == 4);
  CHECK(store::check(db).problems.empty());
}

TEST_CASE("split rows: merge carries them, merging twice adds nothing", "[store][split][merge]") {
  test::TempDir dir;
  const auto source = dir.file("source.sqlite"), target = dir.file("target.sqlite");
  {
    auto db = store::Database::open(source);
    test::insert_collection(db, {{"gpu-a"}, {"gpu-b"}}, {{"a"}, {"b"}}, [](std::size_t, std::size_t v) { return 5.0 + v; });
    add_splits(db);
  }
  {
    // The target's local ids differ from the source's: another machine's run comes first.
    auto db = store::Database::open(target);
    test::insert_collection(db, {{"gpu-z"}}, {{"z"}}, [](std::size_t, std::size_t) { return 1.0; });
  }
  auto db = store::Database::open(target);
  const auto first = store::merge_databases(db, {source}).at(0);
  CHECK(first.added.at("split_result") == 8);
  CHECK(first.added.at("split_part") == 16);
  const auto second = store::merge_databases(db, {source}).at(0);
  CHECK(second.added.at("split_result") == 0);
  CHECK(second.added.at("split_part") == 0);
  CHECK(store::check(db).problems.empty());
  std::vector<store::SplitResult> merged;
  for (auto& r : store::split_results(db))
    if (r.run_uuid != "run-gpu-z") merged.push_back(r);
  auto src = store::Database::open(source, {.create = false, .read_only = true});
  check_same(merged, store::split_results(src));
}

TEST_CASE("collect --split stores each configuration's split beside its whole-frame result", "[collect][split]") {
  test::TempDir dir;
  // The collector's device lock in the test's own directory (ctest runs tests in parallel; see test_collect).
  setenv("VOLPERF_LOCK_DIR", dir.path().c_str(), 1);
  const auto vol = volume::write_volume_set(volume::generate("phantom", {24, 24, 20}, 3), dir.path().string(), "phantom").nhdr;
  const auto db_path = dir.file("c.sqlite");
  collect_split_2(db_path, " " + vol, 3);
  auto db = store::Database::open(db_path, {.create = false, .read_only = true});
  const auto splits = store::split_results(db);
  REQUIRE(splits.size() == 3);
  for (const auto& s : splits) {
    INFO("configuration " << s.seq);
    CHECK(s.parts == 2);
    CHECK(s.n == 2);
    REQUIRE(s.part.size() == 2);
    CHECK(s.frame_ms == Approx(s.slowest_ms + s.composite_ms));
    CHECK(s.slowest_ms == std::max(s.part[0].kernel_ms, s.part[1].kernel_ms));
    REQUIRE(s.image_rmse.has_value());
    CHECK(*s.image_rmse < 0.01);
    CHECK(s.unsplit_ms.has_value());
    for (const auto& p : s.part) {
      CHECK(p.kernel_ms > 0);
      CHECK(p.voxels > 0);
      CHECK(p.bytes >= p.voxels);
    }
  }
  const auto bad = test::run_volperf("--db " + db_path + " collect --volumes " + vol + " --split 3 --no-bench");
  CHECK(bad.exit_code == 2);
}

// report summary's split section: every (device, volume, N) of a real collection, measured beside the work
// model's prediction from each part's counted work, fitted on the other volumes only.
TEST_CASE("report summary compares each volume's split frames with the work model's prediction", "[collect][split][report]") {
  test::TempDir dir;
  setenv("VOLPERF_LOCK_DIR", dir.path().c_str(), 1);
  std::string vols;
  int seed = 1;
  for (const char* kind : {"phantom", "sphere", "cloud"})
    vols += " " + volume::write_volume_set(volume::generate(kind, {24, 24, 20}, std::uint64_t(seed++)),
                                           dir.path().string(), kind).nhdr;
  const auto db_path = dir.file("c.sqlite");
  collect_split_2(db_path, vols, 4);
  REQUIRE(test::run_volperf("--db " + db_path + " report summary --format json --out " + dir.file("out")).exit_code == 0);
  const auto j = nlohmann::json::parse(test::read_file(dir.file("out/summary.json")));
  REQUIRE(j["splits"].size() == 3);  // one per volume: one device, one N
  CHECK(j["split_note"] == "");
  for (const auto& c : j["splits"]) {
    INFO(c.dump());
    CHECK(c["parts"] == 2);
    CHECK(c["configurations"] == 4);
    CHECK(c["slowest_part_ms"].get<double>() > 0);
    CHECK(c["predicted_slowest_part_ms"].get<double>() > 0);
    CHECK(c["calibrated_slowest_part_ms"].get<double>() > 0);  // by the other two volumes
    CHECK(c["imbalance"].get<double>() >= 1);
    CHECK(c["predicted_imbalance"].get<double>() >= 1);
  }
  REQUIRE(test::run_volperf("--db " + db_path + " report summary --format md --out " + dir.file("out")).exit_code == 0);
  CHECK_THAT(test::read_file(dir.file("out/summary.md")), Catch::Contains("## Split frames: measured vs. predicted"));

  // plan --gpus: the device's parts are calibrated by the median of those 3 errors, and every N > 1 interval
  // holds the band of the calibrated errors, each group's against the median of the other two (leave one
  // volume out; 3 groups: the extremes), and says so.
  std::vector<double> log_ratio;
  for (const auto& c : j["splits"])
    log_ratio.push_back(std::log(c["slowest_part_ms"].get<double>() / c["predicted_slowest_part_ms"].get<double>()));
  REQUIRE(log_ratio.size() == 3);
  std::vector<double> sorted = log_ratio;
  std::sort(sorted.begin(), sorted.end());
  const double factor = std::exp(sorted[1]);
  double lowest = 1e300, highest = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const double others = (log_ratio[(i + 1) % 3] + log_ratio[(i + 2) % 3]) / 2;
    lowest = std::min(lowest, std::exp(log_ratio[i] - others)), highest = std::max(highest, std::exp(log_ratio[i] - others));
  }
  {  // the collection skipped the micro-benchmarks: a bandwidth for the catalog step, as bench would store it
    auto db = store::Database::open(db_path);
    db.prepare("INSERT INTO device_measurement (run_id, device_id, metric, width, unit, status, value) "
               "SELECT run_id, device_id, 'bandwidth_triad', 16, 'GB/s', 'ok', 60 FROM run WHERE kind = 'collect'")
        .run();
  }
  const auto p = test::run_volperf("--db " + db_path + " --json plan --volume " + dir.file("phantom.nhdr") +
                                   " --gpus 2 --image 24x24");
  INFO(p.err);
  REQUIRE(p.exit_code == 0);
  const auto k = nlohmann::json::parse(p.out);
  bool said = false, calibrated = false;
  for (const auto& w : k["warnings"]) {
    said = said || w.get<std::string>().find("split frames measured in this database (3 volume x N") != std::string::npos;
    char factor_text[16];
    std::snprintf(factor_text, sizeof factor_text, "%.2fx", factor);
    calibrated = calibrated || (w.get<std::string>().find("split calibration: parts measured on") != std::string::npos &&
                                w.get<std::string>().find(factor_text) != std::string::npos);
  }
  CHECK(said);
  CHECK(calibrated);
  // The measured device's parts carry the factor.
  bool measured_row = false;
  for (const auto& r : k["rows"])
    if (r["gpus"] == 2 && r["source"] == "measured") {
      measured_row = true;
      CHECK_THAT(r["detail"].get<std::string>(), Catch::Contains("the split calibration of this device"));
    }
  CHECK(measured_row);
  int rows = 0;
  for (const auto& r : k["rows"]) {
    if (r["gpus"] != 2 || !r["low_ms"].is_number()) continue;
    ++rows;
    const double predicted = r["predicted_ms"].get<double>();
    CHECK(r["high_ms"].get<double>() >= predicted * std::max(1.0, highest) * (1 - 1e-9));
    CHECK(r["low_ms"].get<double>() <= predicted * std::min(1.0, lowest) * (1 + 1e-9));
  }
  CHECK(rows > 0);

  // A failed configuration leaves no frame behind: each split is still predicted from its own
  // configuration's frame (found by sequence position, not by index). phantom's split of configuration 0
  // goes first, so both summaries predict configurations 1-3; then configuration 0 itself fails.
  auto phantom_split = [&] {
    REQUIRE(test::run_volperf("--db " + db_path + " report summary --format json --out " + dir.file("gap")).exit_code == 0);
    const auto g = nlohmann::json::parse(test::read_file(dir.file("gap/summary.json")));
    for (const auto& c : g["splits"])
      if (c["volume"] == "phantom") return c;
    FAIL("no split of phantom in the summary");
    return nlohmann::json();
  };
  auto db = store::Database::open(db_path);
  const std::string phantom_seq0 =
      "SELECT result_id FROM config_result JOIN volume USING (volume_id) WHERE name = 'phantom' AND seq = 0";
  db.prepare("DELETE FROM split_result WHERE result_id IN (" + phantom_seq0 + ")").run();
  const auto before = phantom_split();
  CHECK(before["configurations"] == 3);
  CHECK(before["predicted_configurations"] == 3);
  db.prepare("UPDATE config_result SET status = 'failed', reason = 'test' WHERE result_id IN (" + phantom_seq0 + ")").run();
  const auto after = phantom_split();
  CHECK(after["predicted_configurations"] == 3);
  CHECK(after["predicted_slowest_part_ms"].get<double>() == Approx(before["predicted_slowest_part_ms"].get<double>()).epsilon(1e-12));
  CHECK(after["slowest_part_ms"] == before["slowest_part_ms"]);
}
