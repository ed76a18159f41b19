// volperf plan through the real binary on databases holding collected ray-caster results.
#include <catch2/catch.hpp>
#include <fstream>
#include <cmath>
#include <nlohmann/json.hpp>

#include "model/validate.hpp"
#include "plan/error_band.hpp"
#include "plan/measured.hpp"
#include "plan/planner.hpp"
#include "plan_support.hpp"
#include "store/database.hpp"
#include "support.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

using namespace volperf;
using test::run_volperf;
using Json = nlohmann::json;

namespace {

// One PoCL-like CPU with a measured 30 GB/s; volumes small (32^3, 40 ms) and big (64^3, 100 ms) at 256x256.
struct SingleDevice {
  test::TempDir dir;
  std::string db = dir.file("v.sqlite"), volume, catalog = dir.file("catalog.csv");

  SingleDevice() {
    REQUIRE(run_volperf("volumes generate --kind sphere --dims 32 32 32 --out " + dir.file("vol") + " --name small").exit_code == 0);
    volume = dir.file("vol/small.nhdr");
    const std::string hash = volume::content_hash(volume::load(volume));
    auto d = store::Database::open(db);
    test::insert_collection(d, {{"pocl-cpu", "AuthenticAMD", "cpu", 30.0, 32, 3000, 24e9}},
                            {{"small", hash, 32, 32, 32}, {"big", "", 64, 64, 64}},
                            [](std::size_t, std::size_t v) { return v == 0 ? 40.0 : 100.0; }, 256, 256);
    test::write_file(catalog, test::catalog_csv({{"NVIDIA", "Test A", 300, 8, 300},
                                                 {"AMD", "Test B", 600, 16, 500},
                                                 {"Intel", "Test C", 120, 4, 0}}));
  }

  Json plan(const std::string& args) const {
    const auto r = run_volperf("--db " + db + " --json plan " + args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return Json::parse(r.out);
  }
};

const Json& row_named(const Json& j, const std::string& name) {
  for (const auto& row : j["rows"])
    if (row["gpu"] == name) return row;
  FAIL("no row " << name);
  static Json none;
  return none;
}

}  // namespace

TEST_CASE("plan with one measured device scales by measured / vendor bandwidth and says it is not validated", "[plan]") {
  SingleDevice s;
  const Json j = s.plan("--volume " + s.volume + " --image 512x512 --fps 30 --catalog " + s.catalog);
  CHECK(j["basis"]["method"] == "bandwidth-scaling");
  CHECK(j["basis"]["validated"] == false);
  CHECK(j["basis"]["note"] == "error not validated: 1 measured device(s)");
  CHECK(j["basis"]["volume_measured"] == true);
  REQUIRE(j["rows"].size() == 4);
  // 40 ms at 256x256 on 30 GB/s; x4 for 512x512; x 30 / vendor bandwidth for a catalog GPU.
  CHECK(row_named(j, "Test B")["predicted_ms"].get<double>() == Approx(40.0 * 4 * 30 / 600).epsilon(1e-12));
  CHECK(row_named(j, "Test A")["predicted_ms"].get<double>() == Approx(40.0 * 4 * 30 / 300).epsilon(1e-12));
  CHECK(row_named(j, "Test C")["predicted_ms"].get<double>() == Approx(40.0 * 4 * 30 / 120).epsilon(1e-12));
  const Json& cpu = row_named(j, "pocl-cpu");
  CHECK(cpu["predicted_ms"].get<double>() == Approx(160.0));
  CHECK(cpu["source"] == "measured");
  CHECK(cpu["device_type"] == "cpu");  // a CPU result stays a CPU result
  // Collected at 256x256: at 512x512 the row is the measured time scaled by pixels, and says so.
  CHECK(cpu["interval_basis"] == "none");
  CHECK(cpu["model"] == "measured, scaled by pixels");
  CHECK(cpu["extrapolated"] == true);
  // No imported cross-GPU data: no interval and no confidence, never a made-up one.
  for (const auto& row : j["rows"]) {
    CHECK(row["low_ms"].is_null());
    CHECK(row["high_ms"].is_null());
    CHECK(row["confidence"].is_null());
    if (row["source"] == "catalog") CHECK(row["extrapolated"] == true);
  }
  CHECK(row_named(j, "Test A")["meets_target"] == true);   // 16 ms within 33.3 ms
  CHECK(row_named(j, "Test C")["meets_target"] == false);  // 40 ms
  CHECK(row_named(j, "Test A")["fps_per_dollar"].get<double>() == Approx(1000.0 / 16 / 300));
  CHECK(row_named(j, "Test C")["fps_per_dollar"].is_null());
  CHECK(j["cheapest_meeting"] == "Test A");
  CHECK(j["meets_any"] == true);
  // No error distribution (one device): "likely" is the predicted time within the budget.
  CHECK_THAT(j["message"].get<std::string>(), Catch::StartsWith("2 of 4 likely meet 30 fps"));
  CHECK(j["likely_meeting"] == 2);
  CHECK(j["cheapest_likely"] == "Test A");
}

TEST_CASE("plan's volume step by size: the cube-root rule with one collected size, the registry fit with two", "[plan]") {
  SingleDevice s;
  {  // a second database whose device collected only the 32^3 volume
    auto d = store::Database::open(s.dir.file("one.sqlite"));
    test::insert_collection(d, {{"pocl-cpu", "AuthenticAMD", "cpu", 30.0, 32, 3000, 24e9}}, {{"small", "", 32, 32, 32}},
                            [](std::size_t, std::size_t) { return 40.0; }, 256, 256);
  }
  const auto r = run_volperf("--db " + s.dir.file("one.sqlite") +
                             " --json plan --file-size 262144 --dims 64 64 64 --bits 8 --image 256x256 --catalog " + s.catalog);
  REQUIRE(r.exit_code == 0);
  const Json j = Json::parse(r.out);
  // 8x the voxels: 2x the samples along a ray, so 80 ms on the CPU and 80 x 30 / 300 on Test A.
  CHECK(row_named(j, "pocl-cpu")["predicted_ms"].get<double>() == Approx(80.0).epsilon(1e-12));
  CHECK(row_named(j, "Test A")["predicted_ms"].get<double>() == Approx(8.0).epsilon(1e-12));
  CHECK(row_named(j, "pocl-cpu")["model"] == "cube-root rule");
  CHECK_THAT(r.err, Catch::Contains("cube-root size rule") && Catch::Contains("not validated"));
  CHECK_THAT(r.err, Catch::Contains("outside the collected"));

  // Two sizes: latency-throughput answers, with its leave-one-volume-out errors behind the CPU's interval.
  const Json two = s.plan("--file-size 150000 --image 256x256 --catalog " + s.catalog);
  CHECK(row_named(two, "pocl-cpu")["model"] == "latency-throughput");
  CHECK(two["basis"]["errors"][0]["kind"] == "size-fit-cv");
  CHECK_THAT(two["basis"]["volume_step"].get<std::string>(), Catch::Contains("latency-throughput"));
  CHECK(two["basis"]["size_fit"] == two["basis"]["volume_step"]);  // the old name, kept
  CHECK(two["basis"]["volume_basis"] == "size");
  const double cpu = row_named(two, "pocl-cpu")["predicted_ms"].get<double>();
  CHECK((cpu > 40.0 && cpu < 100.0));  // between the two collected sizes
  CHECK(row_named(two, "Test A")["predicted_ms"].get<double>() == Approx(cpu * 30 / 300).epsilon(1e-12));
}

TEST_CASE("a CPU-only plan transfers the CPU time by the model the imported CPU-to-GPU timings choose", "[plan]") {
  SingleDevice s;
  test::import_aiwc(s.db);
  const Json j = s.plan("--volume " + s.volume + " --image 512x512 --fps 30 --catalog " + s.catalog);
  CHECK(j["basis"]["validated"] == false);
  CHECK(j["basis"]["method"] == "cpu-to-gpu-transfer");
  REQUIRE(j["basis"]["errors"].size() == 1);
  const auto& e = j["basis"]["errors"][0];
  CHECK(e["kind"] == "transfer-cv");
  // Only a CPU was measured: the band is the CPU-to-GPU transfer's, on the 4 AIWC CPUs and 11 GPUs, of the
  // candidate with the lowest held-out error.
  CHECK(e["transfer"] == "cpu-to-gpu");
  CHECK(e["devices"] == 15);
  CHECK(e["coverage_80"].is_number());
  REQUIRE(j["basis"]["candidates"].size() == 2);
  double best = INFINITY;
  for (const auto& cand : j["basis"]["candidates"]) best = std::min(best, cand["median_rel_error"].get<double>());
  CHECK(e["median_rel_error"].get<double>() == Approx(best));
  CHECK(e["model"] == j["basis"]["model"]);
  for (const auto& row : j["rows"]) {
    if (row["source"] != "catalog") continue;
    CHECK(row["interval_basis"] == "transfer-cv");
    const double p = row["predicted_ms"], lo = row["low_ms"], hi = row["high_ms"];
    CHECK((lo < p && p < hi));
    const double c = row["confidence"];
    CHECK((c >= 0 && c <= 1));
    // Beyond the imported GPUs' 208 to 512 GB/s the row says so and its interval is wider.
    bool outside = false;
    for (const auto& reason : row["extrapolation"]) outside = outside || reason.get<std::string>().find("outside the imported GPUs") != std::string::npos;
    if (row["gpu"] == "Test A") CHECK_FALSE(outside);  // 300 GB/s
    if (row["gpu"] == "Test B") CHECK(outside);        // 600 GB/s
  }
  CHECK(row_named(j, "Test B")["high_ms"].get<double>() / row_named(j, "Test B")["low_ms"].get<double>() >
        row_named(j, "Test A")["high_ms"].get<double>() / row_named(j, "Test A")["low_ms"].get<double>());
}

TEST_CASE("with two imported suites the CPU-to-GPU interval is the error across them, both ways", "[plan][transfer]") {
  SingleDevice s;
  test::import_aiwc(s.db);
  const std::string blender = std::string(VOLPERF_SOURCE_DIR) + "/db/external/blender279/";
  const auto one = run_volperf("--db " + s.db + " --json plan --volume " + s.volume + " --image 512x512 --fps 30");
  REQUIRE(one.exit_code == 0);
  CHECK_THAT(one.err, Catch::Contains("error within one imported suite"));
  REQUIRE(run_volperf("--db " + s.db + " import --source blender279 --devices " + blender + "blender279-devices.csv --timings " +
                      blender + "blender279-timings.csv")
              .exit_code == 0);
  const auto two = run_volperf("--db " + s.db + " --json plan --volume " + s.volume + " --image 512x512 --fps 30");
  REQUIRE(two.exit_code == 0);
  CHECK_THAT(two.err, !Catch::Contains("error within one imported suite"));
  const Json j = Json::parse(two.out);
  const auto& errors = j["basis"]["errors"];
  REQUIRE(errors.size() == 4);  // the pooled band, the two directions, the within-suite choice
  CHECK(errors[0]["kind"] == "transfer-cross-suite");
  CHECK_THAT(errors[0]["data"].get<std::string>(), Catch::Contains("aiwc") && Catch::Contains("blender279"));
  CHECK(errors[1]["data"] == "learned on aiwc, tested on blender279");
  CHECK(errors[2]["data"] == "learned on blender279, tested on aiwc");
  CHECK(errors[3]["kind"] == "transfer-cv");
  // The band weighs both directions alike: its median lies between theirs.
  const double a = errors[1]["median_rel_error"], b = errors[2]["median_rel_error"], pooled = errors[0]["median_rel_error"];
  CHECK(pooled > std::min(a, b));
  CHECK(pooled < std::max(a, b));
  CHECK_THAT(j["message"].get<std::string>(), !Catch::Contains("No GPU meets"));
}

TEST_CASE("with one imported CPU the plan scales by bandwidth and labels the proxy band", "[plan]") {
  SingleDevice s;
  const std::string src = std::string(VOLPERF_SOURCE_DIR) + "/db/external/aiwc/";
  // AIWC's GPUs and one of its CPUs: too few CPUs to learn a transfer from.
  std::string devices, timings, line;
  {
    std::ifstream in(src + "aiwc-devices.csv");
    std::getline(in, line);
    devices = line + "\n";
    bool cpu_kept = false;
    while (std::getline(in, line)) {
      const bool cpu = line.find(",cpu,") != std::string::npos;
      if (cpu && cpu_kept) continue;
      cpu_kept = cpu_kept || cpu;
      devices += line + "\n";
    }
  }
  test::write_file(s.dir.file("devices.csv"), devices);
  REQUIRE(run_volperf("--db " + s.db + " import --format aiwc --devices " + s.dir.file("devices.csv") + " --timings " + src +
                      "aiwc-kernel-times.csv")
              .exit_code == 0);
  const Json j = s.plan("--volume " + s.volume + " --image 512x512 --fps 30 --catalog " + s.catalog);
  CHECK(j["basis"]["method"] == "bandwidth-scaling");
  REQUIRE(j["basis"]["errors"].size() == 1);
  CHECK(j["basis"]["errors"][0]["kind"] == "proxy");
  CHECK(j["basis"]["errors"][0]["model"] == "bandwidth-ratio");
  CHECK(j["basis"]["errors"][0]["transfer"] == "cpu-to-gpu");
  // Its coverage is checked by leaving one CPU out: with one there is nothing to check it on.
  CHECK(j["basis"]["errors"][0]["coverage_80"].is_null());
  double ratio_low = 0;
  for (const auto& row : j["rows"]) {
    if (row["source"] != "catalog") continue;
    CHECK(row["interval_basis"] == "proxy");
    const double p = row["predicted_ms"], lo = row["low_ms"], hi = row["high_ms"];
    // Scaling a CPU by bandwidth predicts GPUs too fast on AIWC: the interval may lie wholly above it.
    CHECK((lo < hi && p < hi));
    if (ratio_low == 0) ratio_low = lo / p;
    CHECK(lo / p == Approx(ratio_low));  // one error distribution for every GPU
  }
  // The point estimate is the same arithmetic with or without the band.
  CHECK(row_named(j, "Test A")["predicted_ms"].get<double>() == Approx(16.0));
}

TEST_CASE("a CPU-only plan's confidence is what its CPU-to-GPU transfer errors support", "[plan]") {
  // Imported kernels whose GPU times are 8x what the bandwidth ratio from a CPU says (+-5 %): the known
  // error of the bandwidth rule (7/8), which a transfer learnt from them does not have.
  const auto import_known = [](SingleDevice& s, int cpus) {
    std::string devices = "device,vendor,name,device_type,stream_processors,bandwidth_gbs,boost_clock_mhz,fp32_gflops\n",
                timings = "device,workload,time_ms\n";
    const double bws[] = {20, 40, 80, 200, 400, 800, 1600};
    for (int d = 3 - cpus; d < 7; ++d) {
      const bool cpu = d < 3;
      devices += "x" + std::to_string(d) + ",Intel,X" + std::to_string(d) + "," + (cpu ? "cpu" : "gpu") + ",64," +
                 std::to_string(bws[d]) + ",1000,100\n";
      for (int w = 0; w < 6; ++w)
        timings += "x" + std::to_string(d) + ",k/" + std::to_string(w) + "," +
                   std::to_string((1 + w) * 1000 / bws[d] * (cpu ? 1.0 : 8.0 * (1 + 0.05 * std::sin(d + 3.0 * w)))) + "\n";
    }
    test::write_file(s.dir.file("d.csv"), devices);
    test::write_file(s.dir.file("t.csv"), timings);
    REQUIRE(run_volperf("--db " + s.db + " import --source known --devices " + s.dir.file("d.csv") + " --timings " +
                        s.dir.file("t.csv"))
                .exit_code == 0);
  };
  SECTION("three imported CPUs: the transfer model knows the GPUs are 8x slower than the ratio says") {
    SingleDevice s;
    import_known(s, 3);
    // Test A: 16 ms by the bandwidth ratio, so 8 x 16 = 128 ms in truth; a 50 ms budget is not met.
    const Json j = s.plan("--volume " + s.volume + " --image 512x512 --budget-ms 50 --catalog " + s.catalog);
    CHECK(j["basis"]["method"] == "cpu-to-gpu-transfer");
    CHECK(j["basis"]["model"] == "pooled-loglog-bw");
    REQUIRE(j["basis"]["errors"].size() == 1);
    CHECK(j["basis"]["errors"][0]["median_rel_error"].get<double>() < 0.06);
    const Json& a = row_named(j, "Test A");
    CHECK(a["predicted_ms"].get<double>() == Approx(128.0).epsilon(0.08));
    CHECK(a["confidence"].get<double>() == 0.0);
    CHECK(a["low_ms"].get<double>() > 50);
  }
  SECTION("one imported CPU: bandwidth scaling, and the band says where the GPU really is") {
    SingleDevice s;
    import_known(s, 1);
    const Json j = s.plan("--volume " + s.volume + " --image 512x512 --budget-ms 50 --catalog " + s.catalog);
    CHECK(j["basis"]["method"] == "bandwidth-scaling");
    REQUIRE(j["basis"]["errors"].size() == 1);
    CHECK(j["basis"]["errors"][0]["transfer"] == "cpu-to-gpu");
    CHECK(j["basis"]["errors"][0]["median_rel_error"].get<double>() == Approx(7.0 / 8).margin(0.01));
    const Json& a = row_named(j, "Test A");
    CHECK(a["predicted_ms"].get<double>() == Approx(16.0));
    CHECK(a["confidence"].get<double>() == 0.0);
    CHECK(a["low_ms"].get<double>() > 16.0 * 7);  // the interval sits where the GPU really is
    for (const auto& row : j["rows"])
      if (row["source"] == "catalog") CHECK(row["confidence"].get<double>() <= (row["predicted_ms"].get<double>() * 7.5 >= 50 ? 0 : 1));
  }
}

TEST_CASE("plan ranks every catalog GPU and measured device, monotone in predicted time", "[plan]") {
  SingleDevice s;
  const Json j = s.plan("--file-size 134217728 --fps 25 --image 1024x1024");
  const auto catalog = Json::parse(run_volperf("--json catalog").out);
  REQUIRE(j["rows"].size() == catalog["count"].get<std::size_t>() + 1);
  double previous = 0;
  std::size_t rank = 0;
  for (const auto& row : j["rows"]) {
    for (const char* field : {"gpu", "predicted_ms", "low_ms", "high_ms", "meets_target", "price_usd", "model", "vram_ok",
                              "confidence", "fps_per_dollar", "extrapolated", "source"})
      CHECK(row.contains(field));
    CHECK(row["rank"] == ++rank);
    const double ms = row["predicted_ms"];
    CHECK(ms >= previous);
    previous = ms;
  }
}

TEST_CASE("plan marks a volume too large for a GPU's memory", "[plan]") {
  SingleDevice s;
  test::write_file(s.catalog, test::catalog_csv({{"NVIDIA", "Small card", 300, 4, 300}, {"NVIDIA", "Big card", 300, 8, 900}}));
  {  // a collected 1 GiB volume, so that 4 GB lies within plan's x1000 of the collected sizes
    auto d = store::Database::open(s.db);
    test::insert_collection(d, {{"pocl-cpu-2", "AuthenticAMD", "cpu", 30.0, 32, 3000, 24e9}}, {{"huge", "", 1024, 1024, 1024}},
                            [](std::size_t, std::size_t) { return 4000.0; }, 256, 256);
  }
  const Json j = s.plan("--file-size 4000000000 --dims 2000 2000 1000 --bits 8 --budget-ms 1000000 --image 512x512 --catalog " +
                        s.catalog);
  // 4e9 voxels + 125 x 125 x 63 bricks + 16 B x 512 x 512 image + 64 KiB TF, within 90 % of the card.
  const double need = 4e9 + 125.0 * 125 * 63 + 16.0 * 512 * 512 + 65536;
  CHECK(j["memory_need"]["total_bytes"].get<double>() == Approx(need));
  const Json& small = row_named(j, "Small card");
  CHECK(small["vram_ok"] == false);
  CHECK(small["meets_target"] == false);  // fast enough, but the volume does not fit
  CHECK(small["vram_needed_gb"].get<double>() == Approx(need / 1e9));
  CHECK(row_named(j, "Big card")["vram_ok"] == true);
  CHECK(row_named(j, "Big card")["meets_target"] == true);
  CHECK(row_named(j, "Big card")["single_allocation_ok"] == false);  // 4 GB > a quarter of 8 GB
}

TEST_CASE("plan says so when no GPU meets the target instead of an empty table", "[plan]") {
  SingleDevice s;
  const std::string args = "--file-size 134217728 --fps 100000 --image 1024x1024";
  const Json j = s.plan(args);
  CHECK(j["meets_any"] == false);
  CHECK(j["rows"].size() > 200);
  for (const auto& row : j["rows"]) CHECK(row["meets_target"] == false);
  CHECK_THAT(j["message"].get<std::string>(), Catch::StartsWith("None of 233 is likely to meet 100000 fps"));
  CHECK(j["likely_meeting"] == 0);
  const auto text = run_volperf("--db " + s.db + " plan " + args + " --top 3");
  CHECK(text.exit_code == 0);  // documented: an unmet target is an answer, not an error
  CHECK_THAT(text.out, Catch::Contains("None of 233 is likely to meet 100000 fps") &&
                           Catch::Contains("the best chance is Radeon Instinct MI350X") && Catch::Contains("fastest predicted"));
}

TEST_CASE("plan filters by vendor and price and keeps the top K", "[plan]") {
  SingleDevice s;
  const std::string base = "--file-size 2097152 --fps 25";
  const Json all = s.plan(base);
  const Json amd = s.plan(base + " --vendor amd");
  CHECK(amd["rows"].size() > 10);
  for (const auto& row : amd["rows"]) CHECK(row["vendor"] == "AMD");
  const Json cheap = s.plan(base + " --max-price 500");
  CHECK(cheap["rows"].size() > 5);
  for (const auto& row : cheap["rows"]) {
    REQUIRE(row["price_usd"].is_number());
    CHECK(row["price_usd"].get<double>() <= 500);
  }
  const Json top = s.plan(base + " --top 3");
  REQUIRE(top["rows"].size() == 3);
  for (std::size_t i = 0; i < 3; ++i) CHECK(top["rows"][i]["gpu"] == all["rows"][i]["gpu"]);
  const Json none = s.plan(base + " --vendor Intel --max-price 1");
  CHECK(none["rows"].empty());
  CHECK_THAT(none["message"].get<std::string>(), Catch::StartsWith("No catalog GPU or measured device matches the filters"));
}

TEST_CASE("plan refuses invalid requests with exit 2 and a message", "[plan]") {
  test::TempDir dir;  // no database: usage errors come before any file is touched
  const std::string db = "--db " + dir.file("none.sqlite") + " plan ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--file-size 1000 --fps -5", "--fps must be 0.001 to 100000 frames per second, not -5"},
      {"--file-size 1000 --fps 0", "--fps must be 0.001 to 100000 frames per second, not 0"},
      {"--file-size 1000 --budget-ms 0", "--target-ms must be 0.01 to 1000000 milliseconds per frame, not 0"},
      {"--file-size 1000 --fps 25 --budget-ms 40", "--fps and --target-ms exclude each other"},
      {"--file-size 1000 --image 0x512", "each side must be 1..16384"},
      {"--file-size 1000 --image 512x-5", "--image must be WIDTHxHEIGHT"},
      {"--file-size 1000 --image 512", "--image must be WIDTHxHEIGHT"},
      {"--fps 25", "give --volume FILE or --file-size BYTES"},
      {"--file-size 0", "--file-size must be a whole number of bytes"},
      {"--file-size 1000 --dims 10 10 10", "--dims X Y Z and --bits B go together"},
      {"--file-size 1000 --dims 10 10 10 --bits 16", "disagrees with --dims 10 10 10 --bits 16 (2000 bytes)"},
      {"--file-size 1000 --top 0", "--top must be at least 1"},
      {"--file-size 1000 --vendor ATI", "--vendor: 'ATI' is not one of NVIDIA, AMD, Intel"},
      {"--file-size 1000 --model magic", "--model: unknown model 'magic'"},
      {"--file-size 1000 --model latency-throughput", "cannot predict an unseen GPU"},
  };
  for (const auto& [args, message] : cases) {
    INFO(args);
    const auto r = run_volperf(db + args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::StartsWith("volperf: error: ") && Catch::Contains(message));
  }
  CHECK_FALSE(std::filesystem::exists(dir.file("none.sqlite")));
}

TEST_CASE("plan without ray-caster timings is exit 3, without a database exit 5", "[plan]") {
  test::TempDir dir;
  const std::string db = dir.file("empty.sqlite");
  REQUIRE(run_volperf("--db " + db + " db init").exit_code == 0);
  const auto empty = run_volperf("--db " + db + " plan --file-size 1000 --fps 25");
  CHECK(empty.exit_code == 3);
  CHECK_THAT(empty.err, Catch::Contains("no ray-caster timings to plan from; run 'volperf collect' first"));
  CHECK(run_volperf("--db " + dir.file("missing.sqlite") + " plan --file-size 1000").exit_code == 5);
}

namespace {

// Four NVIDIA GPUs (names as OpenCL reports them, vendor figures from the embedded catalog) on three
// generated volumes; time = work(volume) x (1000 / bandwidth)^0.9 x a per-GPU factor, at 512x512.
struct FourGpus {
  test::TempDir dir;
  std::string db = dir.file("v.sqlite");
  std::vector<std::string> volumes;

  FourGpus() {
    std::vector<test::FakeVolume> vols;
    for (int edge : {16, 32, 48}) {
      const std::string stem = "v" + std::to_string(edge);
      REQUIRE(run_volperf("volumes generate --kind sphere --dims " + std::to_string(edge) + " " + std::to_string(edge) +
                          " " + std::to_string(edge) + " --out " + dir.file("vol") + " --name " + stem)
                  .exit_code == 0);
      volumes.push_back(dir.file("vol/" + stem + ".nhdr"));
      vols.push_back({stem, volume::content_hash(volume::load(volumes.back())), edge, edge, edge});
    }
    const std::vector<test::FakeDevice> gpus = {{"NVIDIA GeForce RTX 2080", "NVIDIA Corporation", "gpu", 380, 2944, 1710},
                                                {"NVIDIA GeForce RTX 3070", "NVIDIA Corporation", "gpu", 390, 5888, 1725},
                                                {"NVIDIA GeForce RTX 3080", "NVIDIA Corporation", "gpu", 640, 8704, 1710},
                                                {"NVIDIA GeForce RTX 4090", "NVIDIA Corporation", "gpu", 860, 16384, 2520}};
    const double bandwidth[] = {448, 448, 760.3, 1008}, factor[] = {1.05, 0.93, 1.02, 0.97}, work[] = {2.0, 3.5, 5.0};
    auto d = store::Database::open(db);
    test::insert_collection(d, gpus, vols, [&](std::size_t g, std::size_t v) {
      return work[v] * std::pow(1000 / bandwidth[g], 0.9) * factor[g];
    });
  }
};

}  // namespace

TEST_CASE("plan with three or more measured GPUs uses a registry model and its cross-validated interval", "[plan]") {
  FourGpus f;
  const std::string args = "--db " + f.db + " --json plan --volume " + f.volumes[1] + " --fps 500";
  const auto first = run_volperf(args);
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  const Json j = Json::parse(first.out);
  CHECK(j["basis"]["method"] == "model");
  CHECK(j["basis"]["validated"] == true);
  CHECK(j["basis"]["measured_gpus"] == 4);
  CHECK_THAT(j["basis"]["note"].get<std::string>(), Catch::StartsWith("cross-validated"));
  // The chosen model is the candidate with the lowest leave-one-GPU-out median error.
  const std::string chosen = j["basis"]["model"];
  double best = INFINITY;
  for (const auto& c : j["basis"]["candidates"])
    if (c["median_rel_error"].is_number() && c["predicted"].get<double>() >= 0.9 * c["rows"].get<double>())
      best = std::min(best, c["median_rel_error"].get<double>());
  REQUIRE(j["basis"]["candidates"].size() == 5);
  const auto& errors = j["basis"]["errors"];
  REQUIRE(errors.size() == 1);  // the volume was collected: no volume step fit, only the model's CV error
  CHECK(errors[0]["kind"] == "cv");
  CHECK(errors[0]["model"] == chosen);
  CHECK(errors[0]["median_rel_error"].get<double>() == Approx(best));
  CHECK(errors[0]["errors"] == 12);  // 4 GPUs x 3 volumes held out
  CHECK(errors[0]["cached"] == false);

  std::size_t catalog = 0, extrapolated = 0;
  for (const auto& row : j["rows"]) {
    if (row["source"] != "catalog") {
      CHECK(row["interval_basis"] == "measured");
      continue;
    }
    ++catalog;
    CHECK(row["interval_basis"] == "cv");
    CHECK(row["model"] == chosen);
    const double p = row["predicted_ms"], lo = row["low_ms"], hi = row["high_ms"];
    CHECK((lo <= p && p <= hi));
    if (row["gpu"] == "GeForce RTX 5090") {
      CHECK(row["extrapolated"] == true);  // 1792 GB/s, above the measured GPUs' 448 to 1008
      CHECK_THAT(row["extrapolation"][0].get<std::string>(), Catch::StartsWith("bandwidth 1792 GB/s outside"));
    }
    extrapolated += row["extrapolated"].get<bool>();
  }
  CHECK(catalog > 200);
  CHECK(extrapolated < catalog);  // NVIDIA GPUs inside the measured range are not flagged

  // The second query reads the cross-validations from plan_cache and answers the same.
  const auto second = run_volperf(args);
  REQUIRE(second.exit_code == 0);
  const Json k = Json::parse(second.out);
  CHECK(k["basis"]["errors"][0]["cached"] == true);
  CHECK(k["rows"] == j["rows"]);

  // A named model replaces the choice.
  const Json forced = Json::parse(run_volperf(args + " --model naive-ratio").out);
  CHECK(forced["basis"]["model"] == "naive-ratio");
  CHECK(forced["basis"]["candidates"].size() == 1);
}

TEST_CASE("plan's interval is the model's held-out error distribution", "[plan]") {
  FourGpus f;
  const Json j = Json::parse(run_volperf("--db " + f.db + " --json plan --volume " + f.volumes[2] + " --budget-ms 2").out);
  REQUIRE(j["basis"]["method"] == "model");
  const std::string chosen = j["basis"]["model"];
  // Recompute the cross-validation through the model layer on the same data the planner reads.
  auto db = store::Database::open(f.db, {.create = false, .read_only = true});
  auto data = model::load_dataset(db, {.source = "collected", .device_type = "gpu", .image_pixels = plan::reference_pixels});
  plan::enrich_from_catalog(data, plan::load_catalog(std::nullopt));
  const auto v = model::cross_validate(chosen, data, model::Scheme::UnseenGpu);
  std::vector<double> log_errors;
  for (const auto& p : v.predictions)
    if (p.predicted_ms > 0) log_errors.push_back(std::log(p.measured_ms / p.predicted_ms));
  const plan::ErrorBand band(log_errors);
  const Json& row = row_named(j, "GeForce RTX 4080");
  const double p = row["predicted_ms"];
  const auto interval = band.interval(p, 0.8);
  CHECK(row["low_ms"].get<double>() == Approx(interval.low_ms).epsilon(1e-12));
  CHECK(row["high_ms"].get<double>() == Approx(interval.high_ms).epsilon(1e-12));
  // Confidence: the share of held-out errors that would keep the frame within 2 ms.
  std::size_t within = 0;
  for (double e : log_errors) within += p * std::exp(e) <= 2.0;
  CHECK(row["confidence"].get<double>() == Approx(double(within) / double(log_errors.size())));
}

TEST_CASE("plan answers from a database without plan_cache (migrated before schema 0006 existed)", "[plan]") {
  SingleDevice s;
  const Json cached = s.plan("--file-size 2097152 --fps 25 --catalog " + s.catalog);
  {
    auto d = store::Database::open(s.db);
    d.exec("DROP TABLE plan_cache");
  }
  const Json uncached = s.plan("--file-size 2097152 --fps 25 --catalog " + s.catalog);
  CHECK(uncached["rows"] == cached["rows"]);
  auto d = store::Database::open(s.db, {.create = false, .read_only = true});
  CHECK(d.scalar_int("SELECT count(*) FROM sqlite_schema WHERE name = 'plan_cache'") == 0);  // nothing recreated
}

// The answer's first line counts what the rows say, on questions like the shipped ones: a CPU-only
// collection with the AIWC timings imported (what scripts/setup builds), the setup's question, the issue's
// foot at 30 fps and 1920x1080, a 60 GB volume, and the fixture's own volume from 1 to 1000 fps.
TEST_CASE("plan's first line never contradicts its rows", "[plan]") {
  SingleDevice s;
  test::import_aiwc(s.db);
  std::vector<std::string> questions = {"--file-size 2097152 --fps 25 --image 1024x1024",
                                        "--file-size 16777216 --fps 30 --image 1920x1080",
                                        "--file-size 60000000000 --fps 25"};
  for (const char* fps : {"1", "10", "30", "100", "1000"})
    questions.push_back("--volume " + s.volume + " --fps " + fps + " --image 1920x1080");
  for (const auto& question : questions) {
    INFO(question);
    const Json j = s.plan(question);
    const double budget = j["request"]["budget_ms"].get<double>();
    std::size_t likely = 0, surely = 0;
    for (const auto& row : j["rows"]) {
      if (!row["vram_ok"].get<bool>() || row["predicted_ms"].is_null()) continue;
      const double p = row["predicted_ms"].get<double>();
      likely += row["confidence"].is_null() ? p <= budget : row["confidence"].get<double>() >= 0.5;
      surely += row["high_ms"].is_null() ? row["interval_basis"] == "measured" && p <= budget
                                         : row["high_ms"].get<double>() <= budget;
    }
    const std::string message = j["message"].get<std::string>();
    INFO(message);
    if (j["memory_only"] == true) {
      CHECK_THAT(message, Catch::StartsWith("No time for"));
      continue;
    }
    CHECK(j["likely_meeting"] == likely);
    CHECK(j["surely_meeting"] == surely);
    CHECK(surely <= likely);
    const std::string ranked = " of " + std::to_string(j["rows"].size());
    if (likely > 0) {
      CHECK_THAT(message, Catch::StartsWith(std::to_string(likely) + ranked + " likely meet") &&
                              Catch::Contains(std::to_string(surely) + " surely"));
    } else {
      CHECK_THAT(message, Catch::StartsWith("None" + ranked + " is likely to meet"));
      // Saying none is likely is honest only where the rows agree: no row whose confidence says otherwise.
      for (const auto& row : j["rows"])
        if (!row["confidence"].is_null() && row["vram_ok"].get<bool>()) CHECK(row["confidence"].get<double>() < 0.5);
    }
    CHECK_THAT(message, !Catch::Contains("No GPU meets"));
    CHECK_THAT(message, Catch::Contains("fastest") && Catch::Contains(j["rows"][0]["gpu"].get<std::string>()));
  }
}
