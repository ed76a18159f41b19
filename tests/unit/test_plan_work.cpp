// plan --volume on a volume that was never collected: the work step estimates the file's work at the
// collected image (where the rates were fitted) and a request at another image goes by the pixel rule,
// named in a warning, instead of asking the rates to extrapolate across image sizes.
#include <catch2/catch.hpp>
#include <map>
#include <nlohmann/json.hpp>

#include "plan_support.hpp"
#include "store/database.hpp"
#include "support.hpp"

using namespace volperf;
using test::run_volperf;
using Json = nlohmann::json;

namespace {

struct CountedWork {
  test::TempDir dir;
  std::string db = dir.file("w.sqlite"), catalog = dir.file("catalog.csv"), volume = dir.file("g.nhdr");
  CountedWork() {
    {
      auto d = store::Database::open(db);
      test::insert_collection(d, {{"pocl-cpu", "AuthenticAMD", "cpu", 30.0, 32, 3000, 24e9}},
                              {{"v32", "", 32, 32, 32}, {"v40", "", 40, 40, 40}, {"v48", "", 48, 48, 48}, {"v56", "", 56, 56, 56}},
                              [](std::size_t, std::size_t v) { return 2.0 + double(v); });
      // Counted work as the collector stores it, times exactly 0.1 + 1e-6 x samples (the helper's two
      // configurations are 0.9 and 1.1 times the mean), at the camera the collector uses.
      d.exec("UPDATE configuration SET params = json_object('fov_y_deg', 90, 'distance', 2.0, 'width', 512, 'height', 512)");
      d.exec("UPDATE config_result SET rays = 100000, samples_taken = CAST((median_ms - 0.1) * 1e6 AS INTEGER), "
             "bricks_visited = 1000, bricks_skipped = 10, working_set_bytes = 65536");
    }
    test::write_file(catalog, test::catalog_csv({{"NVIDIA", "Test A", 300, 8, 300}}));
    const auto g = run_volperf("volumes generate --kind cloud --dims 36 36 36 --type uint8 --out " + dir.path().string() + " --name g");
    REQUIRE(g.exit_code == 0);
  }
  Json plan(const std::string& image, std::string* err = nullptr) {
    const auto r = run_volperf("--db " + db + " --json plan --volume " + volume + " --image " + image + " --fps 25 --catalog " + catalog);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    if (err) *err = r.err;
    return Json::parse(r.out);
  }
};

std::map<std::string, double> times(const Json& j) {
  std::map<std::string, double> out;
  for (const auto& row : j["rows"]) out[row["gpu"].get<std::string>() + "/" + row["source"].get<std::string>()] = row["predicted_ms"];
  return out;
}

}  // namespace

TEST_CASE("plan --volume: the work is estimated at the collected image, another image by the pixel rule", "[plan]") {
  CountedWork w;
  std::string err_same, err_other;
  const Json same = w.plan("512x512", &err_same), other = w.plan("256x256", &err_other);
  for (const Json* j : {&same, &other}) {
    CHECK((*j)["basis"]["volume_basis"] == "work");
    CHECK_THAT((*j)["basis"]["volume_basis_note"].get<std::string>(), Catch::Contains("collection sequence at 512x512"));
  }
  CHECK_THAT(err_same, !Catch::Contains("by pixel count"));
  CHECK_THAT(err_other, Catch::Contains("times scaled from the collected 512x512 by pixel count (x0.25"));
  // One estimate, one fit: the 256x256 answer is the 512x512 one times a quarter, row by row.
  const auto a = times(same), b = times(other);
  REQUIRE(!a.empty());
  REQUIRE(a.size() == b.size());
  for (const auto& [name, ms] : a) {
    INFO(name);
    REQUIRE(b.count(name));
    CHECK(b.at(name) == Approx(ms / 4).epsilon(1e-9));
  }
}

TEST_CASE("plan --volume --gpus: each part's predicted time per measured device, the slowest sets the frame", "[plan][split]") {
  CountedWork w;
  const auto base = run_volperf("--db " + w.db + " --json plan --volume " + w.volume + " --image 512x512 --catalog " + w.catalog);
  const auto split = run_volperf("--db " + w.db + " --json plan --volume " + w.volume + " --image 512x512 --gpus 4 --catalog " + w.catalog);
  INFO(base.err << split.err);
  REQUIRE(base.exit_code == 0);
  REQUIRE(split.exit_code == 0);
  const Json one = Json::parse(base.out), j = Json::parse(split.out);
  CHECK(j["basis"]["volume_basis"] == "work");
  CHECK_THAT(j["basis"]["volume_basis_note"].get<std::string>(), Catch::Contains("slowest of 4 split parts"));
  const Json* option = nullptr;
  for (const auto& o : j["split"]["options"])
    if (o["gpus"] == 4) option = &o;
  REQUIRE(option);
  REQUIRE((*option)["parts"].size() == 4);
  double slowest = 0, sum = 0, samples = 0;
  for (const auto& p : (*option)["parts"]) {
    const double ms = p["predicted_ms"]["pocl-cpu"];
    CHECK(ms > 0);
    slowest = std::max(slowest, ms), sum += ms;
    samples += p["samples"].get<double>();
  }
  CHECK(samples > 0);
  const Json* cpu = nullptr;
  for (const auto& r : j["rows"])
    if (r["source"] == "measured") cpu = &r;
  REQUIRE(cpu);
  CHECK((*cpu)["gpus"] == 4);
  CHECK((*cpu)["part_ms"].get<double>() == Approx(slowest).epsilon(1e-9));
  CHECK((*option)["imbalance_median"].get<double>() == Approx(slowest / (sum / 4)).epsilon(1e-9));
  CHECK((*cpu)["predicted_ms"].get<double>() == Approx(slowest + (*cpu)["composite_ms"].get<double>()).epsilon(1e-9));
  // The interval is never narrower than the one-GPU row's.
  for (const auto& r : one["rows"])
    if (r["source"] == "measured" && r["low_ms"].is_number())
      CHECK((*cpu)["high_ms"].get<double>() / (*cpu)["low_ms"].get<double>() >=
            r["high_ms"].get<double>() / r["low_ms"].get<double>() * (1 - 1e-12));
}

// A split part's kernel runs over the whole image whatever its work: each part pays the device's measured
// empty frame (store::empty_frame_metric) in place of the work model's launch term; without one the plan
// says the fixed cost is the model's. The one-GPU answer does not change.
TEST_CASE("plan --volume --gpus: each part pays the measured empty frame in place of the fitted launch", "[plan][split]") {
  CountedWork w;
  auto run = [&](const std::string& extra) {
    const auto r = run_volperf("--db " + w.db + " --json plan --volume " + w.volume + " --image 512x512 --catalog " +
                               w.catalog + extra);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return Json::parse(r.out);
  };
  auto parts_ms = [](const Json& j) {
    std::vector<double> out;
    for (const auto& o : j["split"]["options"])
      if (o["gpus"] == 4)
        for (const auto& p : o["parts"]) out.push_back(p["predicted_ms"]["pocl-cpu"].get<double>());
    return out;
  };
  auto set_empty_frame = [&](double ms) {
    auto d = store::Database::open(w.db);
    d.prepare("DELETE FROM device_measurement WHERE metric = 'empty_frame'").run();
    d.prepare("INSERT INTO device_measurement (run_id, device_id, metric, width, unit, status, value, n) "
              "SELECT run_id, device_id, 'empty_frame', 1, 'ms', 'ok', ?, 10 FROM run WHERE kind = 'collect'")
        .bind_all(ms)
        .run();
  };
  const Json one0 = run(""), none = run(" --gpus 4");
  CHECK_THAT(none["warnings"].dump(), Catch::Contains("no empty-frame measurement"));
  set_empty_frame(0.5);
  const Json one1 = run(""), low = run(" --gpus 4");
  set_empty_frame(1.5);
  const Json high = run(" --gpus 4");
  CHECK_THAT(low["warnings"].dump(), !Catch::Contains("no empty-frame measurement"));
  CHECK_THAT(low["basis"]["volume_step"].get<std::string>(), Catch::Contains("measured empty frame"));
  const auto p0 = parts_ms(none), p1 = parts_ms(low), p2 = parts_ms(high);
  REQUIRE(p0.size() == 4);
  REQUIRE(p1.size() == 4);
  REQUIRE(p2.size() == 4);
  for (std::size_t i = 0; i < 4; ++i) {
    INFO("part " << i);
    // Collected and requested at 512x512: the measured frame enters as it is, one for one.
    CHECK(p2[i] - p1[i] == Approx(1.0).epsilon(1e-9));
    // The fitted launch it replaces is one constant of the device: every part moves by the same amount.
    CHECK(p1[i] - p0[i] == Approx(p1[0] - p0[0]).epsilon(1e-9));
  }
  CHECK(times(one1) == times(one0));  // a whole-volume frame keeps the fitted launch
  // At a quarter of the pixels the empty frame is stated as it enters the part's time, a quarter of 1.5 ms.
  const auto quarter = run_volperf("--db " + w.db + " --json plan --volume " + w.volume + " --image 256x256 --catalog " +
                                   w.catalog + " --gpus 4");
  REQUIRE(quarter.exit_code == 0);
  const Json q = Json::parse(quarter.out);
  bool stated = false;
  for (const auto& r : q["rows"])
    if (r["source"] == "measured" && r["gpus"] == 4) {
      stated = true;
      CHECK_THAT(r["detail"].get<std::string>(), Catch::Contains("the measured empty frame (0.375 ms)"));
    }
  CHECK(stated);
}

// The start-up probe chooses a kernel layout per volume; where one device's volumes differ, the answer says the
// models fit them as one device (the layout is not a model feature).
TEST_CASE("plan warns when one device's volumes were timed with different kernel layouts", "[plan]") {
  CountedWork w;
  {
    auto d = store::Database::open(w.db);
    d.exec("UPDATE config_result SET kernel_variant = 'packet', volume_path = 'pairs', tf_path = 'segments'");
  }
  std::string err;
  w.plan("512x512", &err);
  CHECK_THAT(err, !Catch::Contains("kernel layouts"));
  {
    auto d = store::Database::open(w.db);
    d.exec("UPDATE config_result SET volume_path = 'plain' WHERE volume_id = (SELECT volume_id FROM volume WHERE name = 'v32')");
  }
  const Json j = w.plan("512x512", &err);
  CHECK_THAT(err, Catch::Contains("measured device 'pocl-cpu' timed its volumes with 2 kernel layouts (packet/pairs/segments "
                                  "for 3 volume(s), packet/plain/segments for 1 volume(s)"));
  bool in_json = false;
  for (const auto& warning : j["warnings"]) in_json = in_json || warning.get<std::string>().find("kernel layouts") != std::string::npos;
  CHECK(in_json);
}

// Rows collected before schema 14 record no transfer-function path (they read the table): beside newer
// rows of the same device they are another layout.
TEST_CASE("plan warns when one device's volumes were timed with and without the segments path", "[plan]") {
  CountedWork w;
  {
    auto d = store::Database::open(w.db);
    d.exec("UPDATE config_result SET kernel_variant = 'packet', volume_path = 'pairs', tf_path = 'segments'");
    d.exec("UPDATE config_result SET tf_path = NULL WHERE volume_id = (SELECT volume_id FROM volume WHERE name = 'v32')");
  }
  std::string err;
  w.plan("512x512", &err);
  CHECK_THAT(err, Catch::Contains("2 kernel layouts (packet/pairs for 1 volume(s), packet/pairs/segments for 3 volume(s)"));
}
