// volperf render through the command line: real files, real kernels.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"

using volperf::test::run_volperf;
using volperf::test::TempDir;

namespace {

// A generated sphere written as STEM.raw + .dat + .nhdr.
std::string write_sphere(const TempDir& dir) {
  const auto v = volperf::volume::generate("sphere", {24, 24, 20}, 1);
  return volperf::volume::write_volume_set(v, dir.path().string(), "sphere").nhdr;
}

const std::string small = " --image 40x32 --frames 2 --warmup 0";

}  // namespace

TEST_CASE("volperf render --json reports timing, samples, memory and the reference error", "[render][cli]") {
  TempDir dir;
  const auto vol = write_sphere(dir);
  const auto png = dir.file("out.png");
  const auto r = run_volperf("--json render " + vol + small + " --tf opaque --rotate 10,20 --out " + png + " --compare-reference");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["schema_version"] == 1);
  for (const char* f : {"median_ms", "min_ms", "mad_ms", "samples_per_s", "image_rmse"}) CHECK(j[f].is_number());
  CHECK(j["median_ms"].get<double>() > 0);
  CHECK(j["min_ms"].get<double>() <= j["median_ms"].get<double>());
  CHECK(j["samples_per_s"].get<double>() > 0);
  CHECK(j["image_rmse"].get<double>() < 0.01);
  CHECK(j["kernel_ms"].size() == 2);
  CHECK(j["config"]["rotate_y_deg"] == 20.0);
  CHECK(j["config"]["width"] == 40);
  CHECK(j["config_hash"].get<std::string>().size() == 16);
  CHECK(j["memory_bytes"]["total"].get<double>() >= j["memory_bytes"]["volume"].get<double>());
  CHECK(j["visible_bricks"].get<int>() > 0);
  CHECK(j["valid"] == true);
  // The start-up probe's choice is the path the frames used, with every candidate's time.
  const auto& k = j["kernel"];
  CHECK(k["path_choice"]["how"] == "probe");
  CHECK(k["path_choice"]["volume_path"] == k["volume_path"]);
  CHECK(k["path_choice"]["variant"] == k["variant"]);
  CHECK(k["path_choice"]["probe"].size() >= 2);
  CHECK(k["bytes_per_voxel"].get<int>() >= 1);
  // The transfer function's path: segments for the default ramp on the packet kernel, else the table.
  CHECK(k["tf_path"] == (k["variant"] == "packet" ? "segments" : "table"));
  CHECK(j["memory_bytes"]["volume"].get<double>() <= double(k["bytes_per_voxel"].get<int>()) * 24 * 24 * 20 + 8);
  const std::string image = volperf::test::read_file(png);
  REQUIRE(image.size() > 8);
  CHECK(image.substr(1, 3) == "PNG");
}

TEST_CASE("volperf render writes PPM and the human summary", "[render][cli]") {
  TempDir dir;
  const auto vol = write_sphere(dir);
  const auto ppm = dir.file("out.ppm");
  const auto r = run_volperf("render " + vol + small + " --mode mip --sampling nearest --no-ess --out " + ppm);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("median") && Catch::Contains("M samples/s") && Catch::Contains("device memory"));
  CHECK_THAT(volperf::test::read_file(ppm), Catch::StartsWith("P6\n40 32\n255\n"));
}

TEST_CASE("skipping and termination flags change the work, not the answer", "[render][cli]") {
  TempDir dir;
  const auto vol = write_sphere(dir);
  auto samples = [&](const std::string& flags) {
    const auto r = run_volperf("--json render " + vol + small + " --tf soft " + flags);
    REQUIRE(r.exit_code == 0);
    return nlohmann::json::parse(r.out)["samples_per_frame"].get<double>();
  };
  const double accelerated = samples(""), plain = samples("--no-ert --no-ess");
  CHECK(accelerated < plain);
}

TEST_CASE("volperf render --sweep step tabulates speed against error", "[render][cli]") {
  TempDir dir;
  const auto vol = write_sphere(dir);
  const auto r = run_volperf("--json render " + vol + small + " --tf soft --sweep step --sweep-steps 2,0.5,1");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["rows"].size() == 3);
  CHECK(j["finest_step"] == 0.5);
  CHECK(j["rows"][0]["step"] == 0.5);
  CHECK(j["rows"][0]["image_rmse_vs_finest"] == 0.0);
  CHECK(j["rows"][2]["image_rmse_vs_finest"].get<double>() > 0);
  CHECK(j["rows"][0]["samples_per_frame"].get<double>() > j["rows"][2]["samples_per_frame"].get<double>());
  const auto text = run_volperf("render " + vol + small + " --sweep step --sweep-steps 1,2");
  CHECK(text.exit_code == 0);
  CHECK_THAT(text.out, Catch::Contains("RMSE vs step 1.00"));
}

TEST_CASE("bad transfer-function files exit 3 naming the file and line", "[render][cli]") {
  TempDir dir;
  const auto vol = write_sphere(dir);
  const auto tf = dir.file("bad.csv");
  volperf::test::write_file(tf, "value,r,g,b,a\n0,0,0,0,0\n0.5,1,1,1,seven\n");
  auto r = run_volperf("render " + vol + small + " --tf " + tf);
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err, Catch::StartsWith("volperf: error: " + tf + ":3: column 'a': 'seven' is not a number"));
  r = run_volperf("render " + vol + small + " --tf " + dir.file("nothing.csv"));
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err, Catch::Contains("nothing.csv") && Catch::Contains("cannot open"));
  volperf::test::write_file(tf, "0,0,0,0,0\n1,1,1,1,1\n");  // and a good one works
  r = run_volperf("--json render " + vol + small + " --tf " + tf);
  CHECK(r.exit_code == 0);
}

TEST_CASE("bad render options are usage errors, bad volumes input errors", "[render][cli]") {
  TempDir dir;
  const auto vol = write_sphere(dir);
  for (const char* bad : {"--image 40", "--image 0x10", "--rotate 5", "--mode xray", "--step 0", "--sweep angle",
                          "--frames 0", "--downsample 3", "--tf-path texture"}) {
    const auto r = run_volperf("render " + vol + small + " " + bad);
    INFO(bad << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::StartsWith("volperf: error:"));
  }
  const auto missing = run_volperf("render " + dir.file("none.nhdr") + small);
  CHECK(missing.exit_code == 3);
  CHECK_THAT(missing.err, Catch::Contains("none.nhdr"));
}

TEST_CASE("volperf render --tf-path chooses how the packet kernel reads the transfer function", "[render][cli]") {
  TempDir dir;
  const auto vol = write_sphere(dir);
  for (const std::string path : {"table", "segments"}) {
    const auto r = run_volperf("--json render " + vol + small + " --packet 16 --no-ert --tf-path " + path + " --compare-reference");  // the reference has no ERT
    INFO(path << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["kernel"]["tf_path"] == path);
    CHECK_THAT(j["kernel"]["build_options"].get<std::string>(),
               Catch::Contains(path == "table" ? "-D TF_PACKED" : "-D TF_SEGMENTS"));
    CHECK(j["image_rmse"].get<double>() < 1e-3);
  }
  // Where the segments are not possible (half a voxel per sample: the table holds the opacity correction),
  // a request for them renders from the table and says so.
  const auto r = run_volperf("--json render " + vol + small + " --packet 16 --step 0.5 --tf-path segments");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(nlohmann::json::parse(r.out)["kernel"]["tf_path"] == "table");
}

TEST_CASE("a volume beyond 256 MiB is probed on a central crop and rendered from the layout the crop chose", "[render][cli]") {
  TempDir dir;
  // 660^3 uint8 = 287 MB, above render::probe_volume_bytes.
  const auto made = volperf::volume::write_generated("sphere", {660, 660, 660}, 1, volperf::volume::ValueType::UInt8, dir.path().string(), "s");
  const auto r = run_volperf("--json -v render " + made.files.nhdr + " --image 64x64 --frames 2");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  const auto& choice = j["kernel"]["path_choice"];
  CHECK(choice["how"] == "probe");
  CHECK(choice["probe_volume"] == "central 256x256x256 crop (the volume exceeds 256 MiB)");
  CHECK(choice["volume_path"] == j["kernel"]["volume_path"]);
  CHECK(j["valid"] == true);
  CHECK(j["samples_per_frame"].get<double>() > 0);
  CHECK_THAT(r.err, Catch::Contains("peak resident memory"));
}
