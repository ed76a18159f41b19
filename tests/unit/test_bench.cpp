// Micro-benchmarks on the real PoCL device, with arrays and budgets small enough for CI: these tests
// check results and statuses, never performance.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "bench/bench.hpp"
#include "collect/records.hpp"
#include "core/error.hpp"
#include "device/discovery.hpp"
#include "store/records.hpp"
#include "support.hpp"

using namespace volperf;

namespace {

bench::BenchOptions tiny() {
  bench::BenchOptions o;
  o.quick = true;
  o.array_bytes = 2u << 20;  // big enough for one read block at float16, small enough for CI
  o.budget_s = 0.002;
  o.warmup = 1;
  o.min_samples = 3;
  o.max_samples = 8;
  return o;
}

device::Session& session() {
  static device::Session s(device::select(device::discover(), "").front());
  return s;
}

const bench::BenchResult& find(const bench::BenchReport& report, const std::string& metric, int width) {
  for (const auto& r : report.results)
    if (r.metric == metric && r.width == width) return r;
  FAIL("no result for " << metric << " width " << width);
  throw;
}

}  // namespace

TEST_CASE("every benchmark's result check passes on the real device", "[bench]") {
  auto options = tiny();
  options.widths = {1, 16};
  std::vector<std::string> seen;
  const auto report = bench::run_benchmarks(session(), options, [&](const bench::BenchResult& r) {
    seen.push_back(r.metric + "/" + std::to_string(r.width));
  });
  // 5 stream kernels and fp32 at two widths, and the two launch figures.
  REQUIRE(report.results.size() == 5 * 2 + 2 + 2);
  CHECK(seen.size() == report.results.size());
  for (const auto& r : report.results) {
    INFO(r.metric << " width " << r.width << ": " << r.reason);
    REQUIRE(r.status == "ok");
    REQUIRE(r.value);
    CHECK(std::isfinite(*r.value));
    CHECK(*r.value > 0);
    CHECK(*r.min <= *r.value);
    CHECK(*r.value <= *r.max);
    CHECK(r.n == r.samples.size());
    CHECK(r.n >= 3);
    CHECK(r.reason.empty());
  }
  const auto& triad = find(report, "bandwidth_triad", 16);
  REQUIRE(triad.bytes_per_launch);
  CHECK(*triad.bytes_per_launch == 3 * (2u << 20));  // two arrays read, one written
  CHECK(triad.unit == "GB/s");
  CHECK(triad.timer == (session().profiling() ? "device" : "host"));
  CHECK(find(report, "launch_latency", 1).timer == "host");
  REQUIRE(find(report, "fp32_mad", 16).flops_per_launch);
  REQUIRE(report.best_bandwidth_gbs);
  CHECK(std::isfinite(*report.best_bandwidth_gbs));
  CHECK(*report.best_bandwidth_gbs > 0);
  REQUIRE(report.best_fp32_gflops);
  CHECK(*report.best_fp32_gflops >= *find(report, "fp32_mad", 1).value);
  REQUIRE(report.launch_latency_us);
  CHECK(*report.launch_latency_us > 0);
}

TEST_CASE("a kernel given wrong input is a failed row, never a number", "[bench]") {
  auto options = tiny();
  options.widths = {4};
  options.fault = bench::Fault::CorruptInput;
  const auto report = bench::run_benchmarks(session(), options);
  REQUIRE(report.results.size() == 5 + 1 + 2);
  for (const auto& r : report.results) {
    INFO(r.metric << " width " << r.width);
    CHECK(r.status == "failed");
    CHECK_THAT(r.reason, Catch::StartsWith("wrong result"));
    CHECK_FALSE(r.value);
    CHECK(r.samples.empty());
  }
  CHECK(report.failed() == report.results.size());
  CHECK_FALSE(report.best_bandwidth_gbs);
  CHECK_FALSE(report.best_fp32_gflops);
  CHECK_FALSE(report.launch_latency_us);
}

TEST_CASE("unsupported configurations are status rows beside the others", "[bench]") {
  auto options = tiny();
  options.only = {"bandwidth_copy", "fp32_mad"};
  options.widths = {3, 4, 32};
  auto report = bench::run_benchmarks(session(), options);
  REQUIRE(report.results.size() == 6);
  CHECK(find(report, "bandwidth_copy", 4).status == "ok");
  CHECK(find(report, "fp32_mad", 4).status == "ok");
  for (int width : {3, 32})
    for (const char* metric : {"bandwidth_copy", "fp32_mad"}) {
      const auto& r = find(report, metric, width);
      INFO(metric << " " << width);
      CHECK(r.status == "unsupported");
      CHECK_FALSE(r.reason.empty());
      CHECK_FALSE(r.value);
    }

  // Arrays larger than one allocation may be: every stream row says so, the rest still run.
  options.only = {"bandwidth_read", "bandwidth_add", "launch_latency"};
  options.widths = {16};
  options.array_bytes = session().info().max_alloc_bytes + (1u << 20);
  report = bench::run_benchmarks(session(), options);
  REQUIRE(report.results.size() == 3);
  CHECK(find(report, "bandwidth_read", 16).status == "unsupported");
  CHECK_THAT(find(report, "bandwidth_add", 16).reason, Catch::Contains("CL_DEVICE_MAX_MEM_ALLOC_SIZE"));
  CHECK(find(report, "launch_latency", 1).status == "ok");
  CHECK_FALSE(report.best_bandwidth_gbs);
  CHECK(report.launch_latency_us);
}

TEST_CASE("bad benchmark options are usage errors", "[bench]") {
  auto options = tiny();
  options.only = {"bandwidth_nonsense"};
  CHECK_THROWS_AS(bench::check_options(options), Error);
  options = tiny();
  options.min_samples = 0;
  try {
    bench::run_benchmarks(session(), options);
    FAIL("min_samples 0 was accepted");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::Usage);
  }
}

TEST_CASE("stored measurements match the report", "[bench][store]") {
  test::TempDir dir;
  auto db = store::Database::open(dir.file("b.sqlite"));
  const auto device_id = collect::upsert_device(db, session().info());
  const auto run = store::begin_run(db, {.kind = "bench", .device_id = device_id});
  auto options = tiny();
  options.only = {"bandwidth_triad", "fp32_mad", "launch_latency"};
  options.widths = {8, 5};
  const auto report = bench::run_benchmarks(session(), options, [&](const bench::BenchResult& r) {
    bench::store_result(db, run.run_id, device_id, r);
  });
  REQUIRE(report.results.size() == 5);
  CHECK(db.scalar_int("SELECT count(*) FROM device_measurement") == 5);
  for (const auto& r : report.results) {
    INFO(r.metric << " " << r.width);
    auto row = db.prepare(
        "SELECT status, value, min_value, max_value, mad, cv, n, timer, unit, samples, reason, high_variance "
        "FROM device_measurement WHERE run_id = ? AND metric = ? AND width = ?");
    row.bind_all(run.run_id, r.metric, r.width);
    REQUIRE(row.step());
    CHECK(row.text(0) == r.status);
    CHECK(row.real_or_null(1) == r.value);
    CHECK(row.real_or_null(2) == r.min);
    CHECK(row.real_or_null(3) == r.max);
    CHECK(row.real_or_null(4) == r.mad);
    CHECK(row.real_or_null(5) == r.cv);
    CHECK(row.int64(6) == std::int64_t(r.n));
    CHECK(row.text(7) == r.timer);
    CHECK(row.text(8) == r.unit);
    if (r.ok()) {
      CHECK(nlohmann::json::parse(row.text(9)).get<std::vector<double>>() == r.samples);
      CHECK(row.is_null(10));
    } else {
      CHECK(row.is_null(9));
      CHECK(row.text(10) == r.reason);
    }
    CHECK(row.int64(11) == (r.high_variance() ? 1 : 0));
  }
  CHECK(db.scalar_int("SELECT count(*) FROM device_measurement WHERE width = 5 AND status = 'unsupported'") == 2);

  const auto figures = bench::latest_figures(db, session().info().fingerprint);
  REQUIRE(figures);
  CHECK(figures->run_uuid == run.uuid);
  REQUIRE(figures->bandwidth_gbs);
  REQUIRE(figures->fp32_gflops);
  REQUIRE(figures->launch_latency_us);
  CHECK(figures->bandwidth_gbs->value == *report.best_bandwidth_gbs);
  CHECK(figures->fp32_gflops->value == *report.best_fp32_gflops);
  CHECK(figures->launch_latency_us->value == *report.launch_latency_us);
  CHECK_FALSE(bench::latest_figures(db, "no-such-fingerprint"));

  // A later run of one benchmark replaces that figure only.
  const auto later = store::begin_run(db, {.kind = "bench", .device_id = device_id});
  options.only = {"launch_latency"};
  const auto latency = bench::run_benchmarks(session(), options, [&](const bench::BenchResult& r) {
    bench::store_result(db, later.run_id, device_id, r);
  });
  const auto updated = bench::latest_figures(db, session().info().fingerprint);
  REQUIRE(updated);
  CHECK(updated->run_uuid == later.uuid);
  CHECK(updated->launch_latency_us->run_uuid == later.uuid);
  CHECK(updated->launch_latency_us->value == *latency.launch_latency_us);
  CHECK(updated->bandwidth_gbs->run_uuid == run.uuid);
  CHECK(updated->fp32_gflops->value == *report.best_fp32_gflops);
}

TEST_CASE("volperf bench --quick --json stores a run that devices --json shows", "[bench][cli]") {
  test::TempDir dir;
  const std::string db = dir.file("v.sqlite");
  // devices never creates the database it is pointed at.
  const auto before = test::run_volperf("devices --json --db " + db);
  REQUIRE(before.exit_code == 0);
  CHECK_FALSE(std::filesystem::exists(db));
  CHECK(nlohmann::json::parse(before.out)["devices"][0]["measured_bandwidth_gbs"].is_null());

  const auto r = test::run_volperf("bench --quick --json --db " + db);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* field : {"schema_version", "device", "bandwidth_gbs", "fp32_gflops", "launch_latency_us", "results"})
    CHECK(j.contains(field));
  CHECK(j["bandwidth_gbs"].get<double>() > 0);
  CHECK(j["fp32_gflops"].get<double>() > 0);
  CHECK(j["launch_latency_us"].get<double>() > 0);
  REQUIRE(j["results"].size() >= 10);
  for (const auto& row : j["results"])
    for (const char* field : {"metric", "width", "value", "unit", "status"}) CHECK(row.contains(field));
  CHECK(j["device"]["name"].get<std::string>() == session().info().name);

  auto handle = store::Database::open(db, {.create = false, .read_only = true});
  CHECK(handle.scalar_int("SELECT count(*) FROM run WHERE kind = 'bench' AND status = 'complete'") == 1);
  CHECK(handle.scalar_int("SELECT count(*) FROM device_measurement") == std::int64_t(j["results"].size()));

  const auto after = test::run_volperf("devices --json --db " + db);
  REQUIRE(after.exit_code == 0);
  const auto d = nlohmann::json::parse(after.out)["devices"][0];
  CHECK(d["measured_bandwidth_gbs"].get<double>() == Approx(j["bandwidth_gbs"].get<double>()));
  CHECK(d["measured_fp32_gflops"].get<double>() == Approx(j["fp32_gflops"].get<double>()));
  CHECK(d["measured_launch_latency_us"].get<double>() == Approx(j["launch_latency_us"].get<double>()));
  CHECK(d["measured_run"] == j["run"]["uuid"]);
  CHECK(d.contains("stream_processors"));
}

TEST_CASE("volperf bench refuses bad options before touching the database", "[bench][cli]") {
  test::TempDir dir;
  const std::string db = dir.file("v.sqlite");
  auto r = test::run_volperf("bench --only nonsense --db " + db);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error: unknown benchmark 'nonsense'"));
  r = test::run_volperf("bench --device no-such-device-xyz --db " + db);
  CHECK(r.exit_code == 2);
  CHECK_FALSE(std::filesystem::exists(db));
}

TEST_CASE("volperf devices refuses an unusable database and leaves it as it was", "[bench][cli]") {
  test::TempDir dir;
  const std::string db = dir.file("v.sqlite");
  test::write_file(db, "this is not an SQLite database, it only has the name of one\n");
  const auto r = test::run_volperf("devices --json --db " + db);
  CHECK(r.exit_code == 5);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error: " + db));
  CHECK(test::read_file(db) == "this is not an SQLite database, it only has the name of one\n");
}
