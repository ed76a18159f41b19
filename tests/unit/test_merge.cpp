#include <catch2/catch.hpp>
#include <filesystem>
#include <set>
#include <nlohmann/json.hpp>

#include "collect/records.hpp"
#include "core/error.hpp"
#include "core/util.hpp"
#include "device/discovery.hpp"
#include "store/merge.hpp"
#include "store/records.hpp"
#include "merge_support.hpp"
#include "support.hpp"

using namespace volperf;

namespace {

// A database as one machine's collection leaves it: a device, a run with two configurations of one
// volume, their samples, and a micro-benchmark row. `host_tag` makes the device a different machine's.
void populate(const std::string& path, const std::string& host_tag, int configs = 2) {
  auto db = store::Database::open(path);
  device::DeviceInfo d = device::discover().front();
  d.fingerprint += ":" + host_tag;
  const auto device_id = collect::upsert_device(db, d);
  const auto run = store::begin_run(db, {.kind = "collect", .device_id = device_id, .seed = 7});
  db.prepare(R"(INSERT INTO volume (content_hash, name, format, dim_x, dim_y, dim_z, bits, value_type, file_bytes,
                                    added_at) VALUES ('vol-hash-1', 'neghip', 'nrrd', 64, 64, 64, 8, 'uint8', 262144, 'now')
                ON CONFLICT DO NOTHING)").run();
  for (int seq = 0; seq < configs; ++seq) {
    const std::string hash = "cfg-" + std::to_string(seq);
    db.prepare("INSERT INTO configuration (config_hash, params) VALUES (?, json_object('seq', ?)) ON CONFLICT DO NOTHING")
        .bind_all(hash, seq)
        .run();
    db.prepare(R"(INSERT INTO config_result (run_id, volume_id, configuration_id, seq, status, n, median_ms, min_ms,
                                             mad_ms, mean_ms, finished_at)
                  SELECT ?, volume_id, configuration_id, ?, 'ok', 3, ?, 1.0, 0.1, 1.5, 'now'
                  FROM volume, configuration WHERE content_hash = 'vol-hash-1' AND config_hash = ?)")
        .bind_all(run.run_id, seq, 1.5 + seq, hash)
        .run();
    const auto result_id = db.last_insert_id();
    for (int i = 0; i < 3; ++i)
      db.prepare("INSERT INTO sample (result_id, idx, ms) VALUES (?, ?, ?)").bind_all(result_id, i, 1.0 + i).run();
  }
  db.prepare(R"(INSERT INTO device_measurement (run_id, device_id, metric, width, unit, status, value, n)
                VALUES (?, ?, 'bandwidth_copy', 16, 'GB/s', 'ok', 30.0, 5))")
      .bind_all(run.run_id, device_id)
      .run();
  store::finish_run(db, run.run_id, "complete");
}

std::map<std::string, std::int64_t> counts(const std::string& path) { return test::table_counts_of(path); }

}  // namespace

TEST_CASE("merging two machines, twice, gives the counts of merging once", "[merge]") {
  test::TempDir dir;
  const auto a = dir.file("a.sqlite"), b = dir.file("b.sqlite"), target = dir.file("all.sqlite");
  populate(a, "host-a");
  populate(b, "host-b", 3);
  {
    auto db = store::Database::open(target);
    const auto c = store::merge_databases(db, {a, b});
    REQUIRE(c.size() == 2);
    CHECK(c[0].added.at("run") == 1);
    CHECK(c[1].added.at("device") == 1);
    CHECK(c[1].added.at("volume") == 0);  // same content hash as a's volume
    CHECK(c[1].added.at("config_result") == 3);
    CHECK(c[1].added.at("sample") == 9);
  }
  const auto once = counts(target);
  CHECK(once.at("run") == 2);
  CHECK(once.at("device") == 2);
  CHECK(once.at("config_result") == 5);
  CHECK(once.at("sample") == 15);
  CHECK(once.at("configuration") == 3);
  {
    auto db = store::Database::open(target);
    const auto c = store::merge_databases(db, {a, b});
    CHECK(c[0].runs_skipped == 1);
    CHECK(c[0].added.at("sample") == 0);
    CHECK(store::check(db).problems.empty());
  }
  CHECK(counts(target) == once);

  // Averages survive the id remapping: each run's mean of medians is the same as in its source.
  auto db = store::Database::open(target, {.read_only = true});
  CHECK(db.scalar_int("SELECT count(*) FROM volume_average") == 2);
  auto s = db.prepare("SELECT mean_ms FROM volume_average a JOIN run r USING (run_id) ORDER BY configs");
  REQUIRE(s.step());
  CHECK(s.real(0) == Approx(2.0));  // medians 1.5 and 2.5
  REQUIRE(s.step());
  CHECK(s.real(0) == Approx(2.5));  // medians 1.5, 2.5, 3.5
}

TEST_CASE("a foreign, corrupted or conflicting source is refused and the target is unchanged", "[merge]") {
  test::TempDir dir;
  const auto good = dir.file("good.sqlite"), target = dir.file("target.sqlite");
  populate(good, "host-a");
  populate(target, "host-t");
  const auto before = counts(target);

  auto refused = [&](const std::vector<std::string>& sources) {
    auto db = store::Database::open(target);
    try {
      store::merge_databases(db, sources);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };

  const auto foreign = dir.file("foreign.sqlite");
  { sqlite3* raw; sqlite3_open(foreign.c_str(), &raw); sqlite3_exec(raw, "CREATE TABLE t (x)", 0, 0, 0); sqlite3_close(raw); }
  CHECK_THAT(refused({good, foreign}), Catch::Contains("not a volperf database"));

  const auto corrupt = dir.file("corrupt.sqlite");
  populate(corrupt, "host-c");
  {
    std::string bytes = test::read_file(corrupt);
    for (std::size_t i = 4096; i < bytes.size(); i += 7) bytes[i] = char(0xA5);
    test::write_file(corrupt, bytes);
  }
  CHECK_FALSE(refused({good, corrupt}).empty());

  const auto conflicting = dir.file("conflict.sqlite");
  populate(conflicting, "host-a");  // same device fingerprint as good.sqlite ...
  {
    auto db = store::Database::open(conflicting);
    db.exec("UPDATE device SET name = 'renamed card'");  // ... but different content
  }
  CHECK_THAT(refused({good, conflicting}), Catch::Contains("conflicting duplicate device") &&
                                               Catch::Contains(conflicting));
  CHECK_THAT(refused({target}), Catch::Contains("target database itself"));
  CHECK(counts(target) == before);
}

TEST_CASE("volperf merge and export through the command line", "[merge][cli]") {
  test::TempDir dir;
  const auto a = dir.file("a.sqlite"), target = dir.file("t.sqlite");
  populate(a, "host-a");
  const auto r = test::run_volperf("merge --json --db " + target + " " + a);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["merged"][0]["added"]["run"] == 1);

  const auto csv = test::run_volperf("export --what averages --db " + target);
  REQUIRE(csv.exit_code == 0);
  CHECK_THAT(csv.out, Catch::StartsWith("run,host,run_status"));
  CHECK_THAT(csv.out, Catch::Contains("neghip"));
  const auto json = test::run_volperf("export --format json --what samples --db " + target);
  REQUIRE(json.exit_code == 0);
  CHECK(nlohmann::json::parse(json.out)["rows"].size() == 6);

  const auto missing = test::run_volperf("merge --db " + target + " " + dir.file("nope.sqlite"));
  CHECK(missing.exit_code == 2);
}

TEST_CASE("a merge source keeps its bytes and gets no -wal or -shm beside it", "[merge]") {
  test::TempDir dir, sources;
  const auto a = sources.file("a.sqlite"), target = dir.file("all.sqlite");
  populate(a, "host-a");
  const std::string bytes = test::read_file(a);
  auto names = [&] {
    std::set<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(sources.path())) out.insert(e.path().filename().string());
    return out;
  };
  const auto before = names();
  REQUIRE(before == std::set<std::string>{"a.sqlite"});
  const auto r = test::run_volperf("--db " + target + " merge " + a);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(names() == before);
  CHECK(test::read_file(a) == bytes);
  CHECK(counts(target).at("run") == 1);
}
