// plan's volume step (its size fit) and row labels: never faster for a larger volume, how far it extrapolates, what is
// refused, and a measured row that was scaled by pixels says so.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "model/dataset.hpp"
#include "plan/cv_cache.hpp"
#include "plan/planner.hpp"
#include "plan/size_stage.hpp"
#include "plan_support.hpp"
#include "store/database.hpp"
#include "support.hpp"
#include "volume/io.hpp"
#include "volume/stats.hpp"

using namespace volperf;
using test::run_volperf;
using Json = nlohmann::json;

namespace {

// The case: three small collected volumes whose times fall as the size grows (noise, content),
// so a size fit has a negative slope; a CPU and a GPU, at 256x256.
struct FallingTimes : test::CpuGpuCollection {
  FallingTimes()
      : CpuGpuCollection({{"v32", "", 32, 32, 32}, {"v48", "", 48, 48, 48}, {"v64", "", 64, 64, 64}},
                         [](std::size_t dev, std::size_t v) { return (3.0 - double(v)) * (dev == 0 ? 10 : 1); }) {}
};

model::Workload requested(double bytes) {
  model::Workload w;
  w.name = "(requested volume)", w.family = "volume", w.source = "collected", w.bytes = bytes;
  return w;
}

}  // namespace

TEST_CASE("the volume step's size fit never predicts a larger volume faster, from 256 kB to 1 PB", "[plan]") {
  FallingTimes f;
  auto db = store::Database::open(f.db, {.create = false, .read_only = true});
  const auto data = model::load_dataset(db, {.source = "collected", .device_type = std::nullopt,
                                             .image_pixels = plan::reference_pixels});
  REQUIRE(data.devices.size() == 2);
  plan::CvCache cache(db, false);
  std::vector<double> previous(data.devices.size(), 0), at_smallest;
  for (double bytes = 256e3; bytes <= 1.0001e15; bytes *= 2) {
    const auto stage = plan::volume_step_by_size(cache, data, requested(bytes), -1);
    for (std::size_t d = 0; d < data.devices.size(); ++d) {
      const double ms = stage.times[d].ms;
      INFO(data.devices[d].name << " at " << bytes << " bytes: " << ms << " ms, " << stage.times[d].how);
      REQUIRE(std::isfinite(ms));
      CHECK(ms >= previous[d] * (1 - 1e-12));
      previous[d] = ms;
    }
    if (at_smallest.empty())
      for (const auto& t : stage.times) at_smallest.push_back(t.ms);
  }
  // Far beyond the collected sizes the time grows (at least the cube-root rule), it does not stay flat.
  for (std::size_t d = 0; d < data.devices.size(); ++d) CHECK(previous[d] > 100 * at_smallest[d]);
  // Never below a smaller collected volume's measured time (v32: 3 ms on the GPU at 256x256).
  const auto mid = plan::volume_step_by_size(cache, data, requested(100e3), -1);
  for (std::size_t d = 0; d < data.devices.size(); ++d)
    CHECK(mid.times[d].ms >= 4 * (data.devices[d].name == "gpu-a" ? 3.0 : 30.0) * (1 - 1e-9));  // x4: the 512x512 reference
}

TEST_CASE("plan --file-size: non-decreasing rows, the extrapolation factor, a widened interval, memory only far out", "[plan]") {
  FallingTimes f;
  std::map<std::string, double> last;
  double in_range_width = 0;
  int widened_checked = 0;
  for (double bytes : {40e3, 100e3, 262144.0, 1e6, 1e7, 2e8}) {
    const auto r = run_volperf("--db " + f.db + " --json plan --file-size " + std::to_string(std::int64_t(bytes)) +
                               " --image 256x256 --fps 30 --catalog " + f.catalog);
    INFO(bytes << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    const Json j = Json::parse(r.out);
    for (const auto& row : j["rows"]) {
      const std::string name = row["gpu"];
      const double ms = row["predicted_ms"];
      if (last.count(name)) CHECK(ms >= last[name] * (1 - 1e-9));
      last[name] = ms;
      if (row["low_ms"].is_number() && row["source"] == "measured") {
        const double width = row["high_ms"].get<double>() / row["low_ms"].get<double>();
        if (bytes == 100e3) in_range_width = width;
        if (bytes == 2e8 && in_range_width > 0) {
          CHECK(width > in_range_width * 2);  // widened by (2e8/262144)^(1/3) = 9.1 each side
          ++widened_checked;
        }
      }
    }
    if (bytes > 262144) {
      CHECK_THAT(r.err, Catch::Contains("extrapolates by x") && Catch::Contains("widened"));
      CHECK_THAT(j["rows"][0]["extrapolation"].dump(), Catch::Contains("(x"));
    }
  }
  CHECK(widened_checked == 2);  // both measured devices had a size-fit interval to compare
  // Past x1000 of the collected sizes no time model reaches: every device's memory answer, no time, the range this
  // database answers and what to collect, exit 0, and nothing fitted or cached.
  auto cached = [&] { return store::Database::open(f.db, {.create = false, .read_only = true}).scalar_int("SELECT count(*) FROM plan_cache"); };
  const auto before = cached();
  const std::size_t catalog_gpus = 2;  // FallingTimes' catalog
  for (const auto& [size, collect] : std::vector<std::pair<std::string, std::string>>{
           {"1000000000000000", "collect a volume of at least 1.0 TB"}, {"10", "collect a volume of at most 10.0 kB"}}) {
    const auto r = run_volperf("--db " + f.db + " --json plan --file-size " + size + " --fps 30 --catalog " + f.catalog);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const Json j = Json::parse(r.out);
    CHECK(j["memory_only"] == true);
    CHECK(j["basis"]["method"] == "memory-only");
    CHECK(j["rows"].size() >= catalog_gpus);
    for (const auto& row : j["rows"]) {
      CHECK(row["predicted_ms"].is_null());
      CHECK(row["meets_target"] == false);
      CHECK(row["vram_ok"].is_boolean());
    }
    const std::string message = j["message"];
    CHECK_THAT(message, Catch::Contains("plan extrapolates at most x1000 (this database answers 33 B to 262.1 MB)") &&
                            Catch::Contains(collect) && Catch::Contains("hold it on one device"));
    // The table says the same to people.
    const auto text = run_volperf("--db " + f.db + " plan --file-size " + size + " --fps 30 --catalog " + f.catalog);
    CHECK(text.exit_code == 0);
    CHECK_THAT(text.out, Catch::Contains("basis: memory only") && Catch::Contains(collect));
  }
  CHECK(cached() == before);
}

TEST_CASE("plan range errors: exit 2 with the accepted range, no overflowed figure", "[plan]") {
  FallingTimes f;
  const std::string base = "--db " + f.db + " plan --catalog " + f.catalog + " ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--file-size 1e400 --fps 30", "--file-size"},
      {"--file-size 1e30 --fps 30", "--file-size must be a whole number of bytes from 1 to 1e18 (1 EB), not 1e+30"},
      {"--file-size 100000 --fps 1e-300", "--fps must be 0.001 to 100000 frames per second, not 1e-300"},
      {"--file-size 100000 --fps 1e300", "--fps must be 0.001 to 100000 frames per second, not 1e+300"},
      {"--file-size 100000 --budget-ms 1e300", "--target-ms must be 0.01 to 1000000 milliseconds per frame"},
      {"--file-size 100000 --fps 30 --image 99999999x99999999", "--image 99999999x99999999: each side must be 1..16384"},
      {"--file-size 8000000000000 --dims 8000000 1000 1000 --bits 8 --fps 30", "--dims needs three sizes X Y Z, each 1 to 1048576"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = run_volperf(base + args);
    INFO(args << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(message));
    CHECK_THAT(r.err, !Catch::Contains("-2147483648"));
  }
  CHECK(store::Database::open(f.db, {.create = false, .read_only = true}).scalar_int("SELECT count(*) FROM plan_cache") == 0);
}

TEST_CASE("a measured row is 'measured' only at the collected image size, and scaled it says by how much", "[plan]") {
  test::TempDir dir;
  REQUIRE(run_volperf("volumes generate --kind sphere --dims 32 32 32 --out " + dir.file("v") + " --name small").exit_code == 0);
  const std::string volume = dir.file("v/small.nhdr"), db = dir.file("v.sqlite"), catalog = dir.file("c.csv");
  {
    auto d = store::Database::open(db);
    test::insert_collection(d, {{"pocl-cpu", "AuthenticAMD", "cpu", 30.0, 32, 3000, 24e9}},
                            {{"small", volume::content_hash(volume::load(volume)), 32, 32, 32}, {"big", "", 64, 64, 64}},
                            [](std::size_t, std::size_t v) { return v == 0 ? 40.0 : 100.0; }, 256, 256);
  }
  test::write_file(catalog, test::catalog_csv({{"NVIDIA", "Test A", 300, 8, 300}}));
  const auto cpu_row = [&](const std::string& image) {
    const auto r = run_volperf("--db " + db + " --json plan --volume " + volume + " --image " + image + " --fps 30 --catalog " + catalog);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const Json j = Json::parse(r.out);
    for (const auto& row : j["rows"])
      if (row["gpu"] == "pocl-cpu") return row;
    FAIL("no pocl-cpu row in " << r.out);
    return Json();
  };
  const Json same = cpu_row("256x256");
  CHECK(same["model"] == "measured");
  CHECK(same["interval_basis"] == "measured");
  CHECK(same["extrapolated"] == false);
  CHECK(same["predicted_ms"].get<double>() == Approx(40.0));

  const Json scaled = cpu_row("1920x1080");
  CHECK(scaled["model"] == "measured, scaled by pixels");
  CHECK(scaled["interval_basis"] == "none");
  CHECK(scaled["extrapolated"] == true);
  CHECK_THAT(scaled["detail"].get<std::string>(), Catch::StartsWith("measured at 256x256") && Catch::EndsWith("scaled by pixels x31.64"));
  CHECK(scaled["predicted_ms"].get<double>() == Approx(40.0 * 1920 * 1080 / (256 * 256)));
}

namespace {

// A size ladder: five sizes 8x apart in bytes (16^3 to 256^3), times growing as a + b x bytes with a ripple.
std::vector<test::FakeVolume> ladder_rungs() {
  std::vector<test::FakeVolume> rungs;
  for (int e : {16, 32, 64, 128, 256}) rungs.push_back({"rung" + std::to_string(e), "", e, e, e});
  return rungs;
}

struct Ladder : test::CpuGpuCollection {
  Ladder()
      : CpuGpuCollection(ladder_rungs(), [rungs = ladder_rungs()](std::size_t dev, std::size_t v) {
          const double bytes = rungs[v].file_bytes();
          return (0.5 + bytes / 2e6) * (dev == 0 ? 10 : 1) * (1 + 0.04 * std::sin(3.0 * v + dev));
        }, "ladder.sqlite") {}
};

}  // namespace

TEST_CASE("report extrapolation: each volume from smaller ones by size ratio, and the largest left out", "[plan][cli]") {
  Ladder l;
  const auto r = run_volperf("--db " + l.db + " --json report extrapolation --model latency-throughput --train-max-bytes 262144 "
                             "--format json --out-dir " + l.dir.file("out"));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Json j = Json::parse(r.out)["report"];
  CHECK(j["model"] == "latency-throughput");
  std::size_t errors = 0;
  for (const auto& b : j["by_ratio"]) errors += b["errors"].get<std::size_t>();
  CHECK(errors > 10);
  // Rungs x8 apart: no error below x8 (bin (1, 2]), those at x8 in (2, 8]; from rungs whose times are nearly
  // flat (latency) the fit cannot see the linear growth of the larger ones, so the error grows with the ratio.
  const auto& bins = j["by_ratio"];
  CHECK(bins[0]["errors"] == 0);
  CHECK(bins[1]["errors"].get<int>() > 0);
  CHECK(bins[2]["errors"].get<int>() > 0);
  CHECK(bins[1]["median_rel_error"].get<double>() < bins[2]["median_rel_error"].get<double>());
  CHECK(bins[2]["median_log_error"].get<double>() > 0);  // predicted too fast, as extrapolating a latency floor does
  // Leave the largest out: fitted on 16^3..64^3, the 128^3 and 256^3 rungs on both devices predicted.
  const auto& largest = j["leave_largest_out"];
  CHECK(largest["summary"]["errors"] == 4);
  for (const auto& p : largest["predictions"]) CHECK(p["bytes"].get<double>() > 262144);
  CHECK(std::filesystem::exists(l.dir.file("out/extrapolation.json")));
  // The table for people, and bad options.
  const auto md = run_volperf("--db " + l.db + " report extrapolation --model latency-throughput --out-dir " + l.dir.file("out"));
  CHECK(md.exit_code == 0);
  CHECK_THAT(test::read_file(l.dir.file("out/extrapolation.md")), Catch::Contains("## Leave the largest out"));
  CHECK(run_volperf("--db " + l.db + " report extrapolation --model nope").exit_code == 2);
  CHECK(run_volperf("--db " + l.db + " report extrapolation --train-max-bytes -1").exit_code == 2);
}

TEST_CASE("beyond the collected sizes the interval is the measured error of extrapolating that far, where it was measured", "[plan]") {
  Ladder l;
  const std::string& db = l.db;
  const std::string& catalog = l.catalog;
  auto plan = [&](double bytes) {
    const auto r = run_volperf("--db " + db + " --json plan --file-size " + std::to_string(std::int64_t(bytes)) +
                               " --image 256x256 --fps 30 --catalog " + catalog);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return std::make_pair(Json::parse(r.out), r.err);
  };
  // x8 beyond the largest rung (16.8 MB): the ladder measured predictions x8 larger from smaller ones.
  const auto [near, near_err] = plan(8 * 16777216.0);
  bool measured = false;
  for (const auto& e : near["basis"]["errors"]) measured = measured || e["kind"] == "extrapolation-cv";
  CHECK(measured);
  CHECK_THAT(near["basis"]["extrapolation_note"].get<std::string>(), Catch::StartsWith("measured: "));
  CHECK_THAT(near_err, Catch::Contains("its interval is the measured error of extrapolating that far") &&
                           !Catch::Contains("widened by"));
  // x500 beyond: the validation does not reach that far, so the rule widens the interval and says so.
  const auto [far, far_err] = plan(500 * 16777216.0);
  for (const auto& e : far["basis"]["errors"]) CHECK(e["kind"] != "extrapolation-cv");
  CHECK_THAT(far_err, Catch::Contains("widened by") && Catch::Contains("a rule: predicting collected volumes from smaller "
                                                                       "ones reaches x"));
}
