// plan --gpus: a volume larger than any one GPU gets N > 1 with the memory of its largest kd-split part,
// N = 1 is the one-GPU answer, a volume no N <= 64 holds says so, and the split rows' intervals are never
// narrower than the one-GPU ones. Planned from a database written as 'volperf collect' writes it.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "plan/interconnect.hpp"
#include "plan/memory.hpp"
#include "plan/split_check.hpp"
#include "plan_support.hpp"
#include "scene/split.hpp"
#include "store/database.hpp"
#include "support.hpp"

using namespace volperf;
using test::run_volperf;
using Json = nlohmann::json;

namespace {

// One measured GPU and three collected 16-bit volumes up to 512^3 (268 MB): plan answers up to x1000 beyond.
struct BigVolumes {
  test::TempDir dir;
  std::string db = dir.file("s.sqlite"), catalog = dir.file("catalog.csv");
  BigVolumes() {
    auto d = store::Database::open(db);
    test::insert_collection(d, {{"gpu-a", "NVIDIA Corporation", "gpu", 400.0}},
                            {{"v256", "", 256, 256, 256, 16}, {"v384", "", 384, 384, 384, 16}, {"v512", "", 512, 512, 512, 16}},
                            [](std::size_t, std::size_t v) { return 4.0 + 3.0 * double(v); });
    test::write_file(catalog, test::catalog_csv({{"NVIDIA", "Test A", 400, 24, 1000}, {"NVIDIA", "Test B", 2000, 80, 20000}}));
  }
  test::CommandResult plan(const std::string& args) {
    return run_volperf("--db " + db + " --json plan --image 512x512 --catalog " + catalog + " " + args);
  }
};

std::map<std::string, Json> rows_by_gpu(const Json& j) {
  std::map<std::string, Json> out;
  for (const auto& r : j["rows"]) out[r["gpu"].get<std::string>() + "/" + r["source"].get<std::string>()] = r;
  return out;
}

// What a GPU holds for one part of the kd-split of `dims` into n: the largest part, its bricks, the image
// and the buffer the composite is received into.
double part_need(std::array<std::uint32_t, 3> dims, int n, int width, int height) {
  const auto split = scene::kd_split(dims, n);
  std::uint64_t most = 0;
  std::array<std::uint32_t, 3> d{};
  for (const auto& p : split.parts)
    if (p.voxels() > most) most = p.voxels(), d = p.voxel_dims();
  const auto need = plan::memory_need({double(most) * 2, d, 16u}, width, height);
  return need.total() + 16.0 * width * height;
}

}  // namespace

TEST_CASE("plan --gpus auto: a 4096^3 16-bit volume gets N > 1 with each part's memory from the kd-split", "[plan][split]") {
  BigVolumes b;
  const auto r = b.plan("--file-size 137438953472 --dims 4096 4096 4096 --bits 16 --gpus auto");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Json j = Json::parse(r.out);
  CHECK(j["request"]["gpus"] == "auto");
  CHECK_THAT(j["split"]["shape_basis"].get<std::string>(), Catch::Contains("dimensions"));
  auto rows = rows_by_gpu(j);
  REQUIRE(rows.count("Test A/catalog"));
  REQUIRE(rows.count("Test B/catalog"));
  // 137 GB fits neither card; the smallest N whose largest part fits 90 % of 24 GB is 8, of 80 GB 2.
  const Json &a = rows["Test A/catalog"], &bb = rows["Test B/catalog"];
  CHECK(a["gpus"] == 8);
  CHECK(bb["gpus"] == 2);
  CHECK(a["memory_per_gpu_bytes"].get<double>() == Approx(part_need({4096, 4096, 4096}, 8, 512, 512)).epsilon(1e-12));
  CHECK(bb["memory_per_gpu_bytes"].get<double>() == Approx(part_need({4096, 4096, 4096}, 2, 512, 512)).epsilon(1e-12));
  CHECK(a["vram_ok"] == true);
  CHECK(a["total_price_usd"].get<double>() == 8000);
  CHECK(a["fps_per_dollar"].get<double>() == Approx(1000.0 / a["predicted_ms"].get<double>() / 8000));
  for (const Json* row : {&a, &bb}) {
    CHECK((*row)["predicted_ms"].get<double>() > (*row)["part_ms"].get<double>());  // compositing on top
    CHECK((*row)["composite_ms"].get<double>() > 0);
    CHECK_THAT((*row)["interconnect"]["name"].get<std::string>(), Catch::Contains("PCIe"));
    CHECK((*row)["dominant"].is_string());
  }
  // N = 1 was answered (137 GB is within x1000 of the collected 268 MB) and fits neither card.
  CHECK(j["split"]["options"][0]["gpus"] == 1);
  CHECK(j["split"]["options"][0]["answered"] == true);
  CHECK_THAT(j["warnings"].dump(), Catch::Contains("compositing is not measured"));
}

TEST_CASE("plan --gpus: N = 1 is the one-GPU answer exactly, N = 4 never has a narrower interval", "[plan][split]") {
  BigVolumes b;
  const std::string volume = "--file-size 1073741824 --dims 1024 1024 512 --bits 16 --fps 30";
  const auto one = b.plan(volume), split1 = b.plan(volume + " --gpus 1"), split4 = b.plan(volume + " --gpus 4");
  INFO(one.err << split1.err << split4.err);
  REQUIRE(one.exit_code == 0);
  REQUIRE(split1.exit_code == 0);
  REQUIRE(split4.exit_code == 0);
  auto base = rows_by_gpu(Json::parse(one.out)), n1 = rows_by_gpu(Json::parse(split1.out)), n4 = rows_by_gpu(Json::parse(split4.out));
  REQUIRE(base.size() == n1.size());
  REQUIRE(!base.empty());
  for (const auto& [name, row] : base) {
    INFO(name);
    REQUIRE(n1.count(name));
    for (const char* k : {"predicted_ms", "low_ms", "high_ms", "meets_target", "vram_needed_gb", "price_usd", "confidence"})
      CHECK(n1[name][k] == row[k]);
    CHECK(n1[name]["gpus"] == 1);
    REQUIRE(n4.count(name));
    CHECK(n4[name]["gpus"] == 4);
    if (!row["low_ms"].is_number()) continue;
    const double single = row["high_ms"].get<double>() / row["low_ms"].get<double>();
    CHECK(n4[name]["high_ms"].get<double>() / n4[name]["low_ms"].get<double>() >= single * (1 - 1e-12));
  }
}

TEST_CASE("plan --gpus auto: a volume no 64 GPUs hold says so", "[plan][split]") {
  BigVolumes b;
  const auto r = b.plan("--file-size 1000000000000000000 --gpus auto");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const Json j = Json::parse(r.out);
  CHECK_THAT(j["message"].get<std::string>(), Catch::Contains("fits no number of GPUs up to 64"));
  CHECK_THAT(j["split"]["shape_basis"].get<std::string>(), Catch::Contains("size only"));
  REQUIRE(j["rows"].size() == 2);
  for (const auto& row : j["rows"]) {
    CHECK(row["gpus"].is_null());
    CHECK(row["vram_ok"] == false);
  }
}

TEST_CASE("plan --gpus: a count that is not a power of two up to 64, or --not-resident alone, is a usage error", "[plan][split]") {
  BigVolumes b;
  for (const char* bad : {"--gpus 3", "--gpus 128", "--gpus 0", "--gpus many", "--not-resident"}) {
    INFO(bad);
    const auto r = b.plan(std::string("--file-size 1073741824 ") + bad);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(std::string(bad).find("resident") != std::string::npos ? "--not-resident" : "--gpus"));
  }
}

TEST_CASE("split compositing: binary-swap bytes and messages over the link inferred from the catalog row", "[plan][split]") {
  plan::CatalogGpu pcie3{.vendor = "NVIDIA", .name = "Old", .architecture = "Pascal", .vram_gb = 8, .release_date = "2017-05-01"};
  plan::CatalogGpu pcie4 = pcie3, sxm = pcie3, oam = pcie3;
  pcie4.release_date = "2022-10-12";
  sxm.name = "H100 SXM5 80 GB", sxm.architecture = "Hopper";
  oam.vendor = "AMD", oam.name = "MI300X", oam.architecture = "CDNA 3.0", oam.vram_gb = 192;
  CHECK(plan::interconnect_of(pcie3).name == "PCIe 3.0 x16");
  CHECK(plan::interconnect_of(pcie4).name == "PCIe 4.0 x16");
  CHECK(plan::interconnect_of(sxm).name == "NVLink 4");
  CHECK(plan::interconnect_of(oam).name == "Infinity Fabric");
  const auto link = plan::interconnect_of(pcie4);
  CHECK(plan::compositing_cost(1, 512, 512, link).ms == 0);
  // N = 4: 2 rounds, then 3 tiles gathered; 2 (1 - 1/4) x 16 x 512^2 bytes at 25 GB/s plus 5 messages of 10 us.
  const auto c = plan::compositing_cost(4, 512, 512, link);
  CHECK(c.rounds == 2);
  CHECK(c.bytes_per_gpu == 2 * 0.75 * 16 * 512 * 512);
  CHECK(c.ms == Approx(c.bytes_per_gpu / 25e9 * 1e3 + 5 * 0.010).epsilon(1e-12));
  // An NVLink part is uploaded over its PCIe host link, not over NVLink.
  const auto nv = plan::interconnect_of(sxm);
  CHECK(plan::upload_ms(1e9, nv) == Approx(1e9 / (nv.host_gbs * 1e9) * 1e3));
  CHECK(nv.host_gbs < nv.gbs);
}

TEST_CASE("plan --gpus prints a table with N, memory per GPU, the total price and the dominant term", "[plan][split]") {
  BigVolumes b;
  const auto r = run_volperf("--db " + b.db + " plan --image 512x512 --catalog " + b.catalog +
                             " --file-size 137438953472 --dims 4096 4096 4096 --bits 16 --gpus 8 --fps 1");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("kd-split of 4096x4096x4096"));
  CHECK_THAT(r.out, Catch::Contains("GB/GPU"));
  CHECK_THAT(r.out, Catch::Contains("USD total"));
  CHECK_THAT(r.out, Catch::Contains("dominant"));
  CHECK_THAT(r.out, Catch::Contains("8000"));  // 8 x Test A's $1000
  CHECK_THAT(r.out, Catch::Contains("with 8 GPUs each"));
}

TEST_CASE("split calibration: the median measured/predicted factor per device, errors leave one volume out", "[plan][split]") {
  auto check = [](std::string device, std::string volume, int parts, double measured, double predicted) {
    plan::SplitCheck c;
    c.device = std::move(device), c.volume = std::move(volume), c.parts = parts;
    c.measured_slowest_ms = measured, c.predicted_slowest_ms = predicted;
    return c;
  };
  std::vector<plan::SplitCheck> checks = {
      check("a", "v1", 2, 1.1, 1.0), check("a", "v2", 2, 2.4, 2.0), check("a", "v3", 2, 1.3, 1.0),
      check("a", "v4", 4, 4.0, 2.0),
      check("b", "v1", 2, 3.0, 1.0), check("b", "v2", 2, 3.0, 1.0),  // too few groups for a factor
      check("a", "v5", 2, 1.0, model::missing)};             // not predicted: no part in either
  const auto factors = plan::split_calibration(checks);
  REQUIRE(factors.size() == 1);
  // log ratios of a: 1.1, 1.2, 1.3, 2.0; the median of four is the mean of the middle two logs.
  CHECK(factors.at("a") == Approx(std::sqrt(1.2 * 1.3)));
  plan::calibrate_leaving_volume_out(checks);
  CHECK(checks[0].calibrated_slowest_ms == Approx(1.0 * 1.3));  // v1 of a: 1.0 x the median of 1.2, 1.3, 2.0
  CHECK_FALSE(checks[4].calibrated_slowest_ms > 0);           // b: one other volume only
  const auto errors = plan::calibrated_split_log_errors(checks);
  REQUIRE(errors.size() == 4);  // b's groups have one other each, too few
  // v4 against the median of 1.1, 1.2, 1.3 (the other volumes'): log(2.0 / 1.2).
  CHECK(errors.back() == Approx(std::log(2.0 / 1.2)));
  // v1 against the median of 1.2, 1.3, 2.0: log(1.1 / 1.3).
  CHECK(errors.front() == Approx(std::log(1.1 / 1.3)));
  CHECK(std::is_sorted(errors.begin(), errors.end()));
}
