// volperf frame through the command line: real files, real kernels, a real database.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "frame/features.hpp"
#include "store/database.hpp"
#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"

using volperf::test::run_volperf;
using volperf::test::TempDir;

namespace {

std::string write_phantom(const TempDir& dir) {
  const auto v = volperf::volume::generate("phantom", {40, 40, 32}, 3);
  return volperf::volume::write_volume_set(v, dir.path().string(), "phantom").nhdr;
}

const std::string quick = " --image 32x24 --repeats 2 --warmup 0 --train 12";

}  // namespace

TEST_CASE("volperf frame --json reports accuracy, cost, every frame and the ablation, and stores the frames", "[frame][cli]") {
  TempDir dir;
  const auto vol = write_phantom(dir);
  const auto db = dir.file("f.sqlite"), csv = dir.file("frames.csv");
  const auto r = run_volperf("--db " + db + " --json frame --volume " + vol + quick + " --test 8 --sequence realistic --csv " + csv);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["schema_version"] == 1);
  for (const char* f : {"train_r2", "test_r2", "test_median_rel_error", "predict_us", "median_frame_ms", "feature_us"})
    CHECK(j[f].is_number());
  CHECK(j["r2_on"] == "milliseconds");
  CHECK(j["median_frame_ms"].get<double>() > 0);
  REQUIRE(j["frames"].size() == 20);
  int test_frames = 0;
  for (const auto& f : j["frames"]) {
    CHECK(f["measured_ms"].get<double>() > 0);
    CHECK(f["predicted_ms"].get<double>() > 0);
    for (const char* k : {"rot_x", "rot_y", "depth", "footprint", "alpha", "est_samples_ert"}) CHECK(f[k].is_number());
    CHECK(f["probe_rays"] == volperf::frame::default_probe_resolution * (volperf::frame::default_probe_resolution * 3 / 4));  // the default pre-pass resolution, whatever the image size
    test_frames += f["role"] == "test";
  }
  CHECK(test_frames == 8);
  // Both forms were tried; the model is the one with the better leave-one-out R^2 (which one wins depends
  // on the measured times, so the test checks the rule, not the winner).
  REQUIRE(j["form_selection"].size() == 2);
  const auto& forms = j["form_selection"];
  auto score = [](const nlohmann::json& f) { return f["loo_r2"].is_number() ? f["loo_r2"].get<double>() : -1e300; };
  const bool first_wins = score(forms[0]) >= score(forms[1]);
  CHECK(j["model"]["form"] == forms[first_wins ? 0 : 1]["form"]);
  CHECK(j["model"]["floor_ms"].get<double>() > 0);
  CHECK(j["thesis"]["model"]["terms"].size() == 5);
  CHECK(j["ablation"].size() >= 8);
  CHECK(j["settings"]["sequence"] == "realistic");

  const std::string text = volperf::test::read_file(csv);
  CHECK(text.rfind("role,seq,measured_ms,predicted_ms", 0) == std::string::npos);  // mad_ms sits between
  CHECK(text.rfind("role,seq,measured_ms,mad_ms,min_ms,predicted_ms,model_ms,thesis_ms", 0) == 0);
  CHECK(std::count(text.begin(), text.end(), '\n') == 21);

  auto handle = volperf::store::Database::open(db, {.create = false, .read_only = true});
  CHECK(handle.scalar_int("SELECT count(*) FROM frame") == 20);
  CHECK(handle.scalar_int("SELECT count(*) FROM frame WHERE role = 'test' AND sequence = 'realistic'") == 8);
  CHECK(handle.scalar_int("SELECT count(*) FROM frame_model") == 2);
  CHECK(handle.scalar_int("SELECT count(*) FROM run WHERE kind = 'frame' AND status = 'complete'") == 1);

  // Refit from the database alone: other model options, the stored frames, nothing written.
  const std::string before = volperf::test::read_file(db);
  const std::string refit_csv = dir.file("refit.csv");
  const auto refit = run_volperf("--db " + db + " --json frame --refit latest --form nonnegative --terms est_samples_ert --window 0 --csv " +
                                 refit_csv);
  INFO(refit.err);
  REQUIRE(refit.exit_code == 0);
  const auto k = nlohmann::json::parse(refit.out);
  // The refit writes its own frames' CSV too: the stored measurements beside the refitted predictions.
  const std::string refit_text = volperf::test::read_file(refit_csv);
  CHECK(refit_text.rfind("role,seq,measured_ms,mad_ms,min_ms,predicted_ms,model_ms,thesis_ms", 0) == 0);
  CHECK(std::count(refit_text.begin(), refit_text.end(), '\n') == 21);
  CHECK(k["run_uuid"] == j["run_uuid"]);
  CHECK(k["model"]["form"] == "nonnegative");
  REQUIRE(k["frames"].size() == 20);
  for (std::size_t i = 0; i < 20; ++i) CHECK(k["frames"][i]["measured_ms"] == j["frames"][i]["measured_ms"]);
  CHECK(k["test_r2"].is_number());
  CHECK(volperf::test::read_file(db) == before);
  const auto unknown = run_volperf("--db " + db + " frame --refit 00000000-0000-0000-0000-000000000000");
  CHECK(unknown.exit_code == 3);
  CHECK(unknown.err.find("no frame run '00000000") != std::string::npos);
  CHECK(run_volperf("--db " + db + " frame --refit latest --volume x.nhdr").exit_code == 2);

  // --train N refits on the first N stored training frames (the frames a run with --train N measures), the
  // same test frames; more than the run holds is bad input naming the database.
  const auto fewer = run_volperf("--db " + db + " --json frame --refit latest --train 10 --form nonnegative --terms est_samples_ert --window 0");
  INFO(fewer.err);
  REQUIRE(fewer.exit_code == 0);
  const auto fj = nlohmann::json::parse(fewer.out);
  REQUIRE(fj["frames"].size() == 18);
  for (std::size_t i = 0; i < 10; ++i) {
    CHECK(fj["frames"][i]["role"] == "train");
    CHECK(fj["frames"][i]["measured_ms"] == j["frames"][i]["measured_ms"]);
  }
  for (std::size_t i = 10; i < 18; ++i) CHECK(fj["frames"][i]["measured_ms"] == j["frames"][i + 2]["measured_ms"]);
  CHECK(fj["settings"]["refit"]["train"] == 10);
  // Fitted on those 10 frames: the floor is half the fastest of them (a coefficient may sit at the
  // non-negativity bound, 0, in both fits, so comparing coefficients proves nothing).
  double fastest = INFINITY;
  for (std::size_t i = 0; i < 10; ++i) fastest = std::min(fastest, j["frames"][i]["measured_ms"].get<double>());
  CHECK(fj["model"]["floor_ms"].get<double>() == Approx(0.5 * fastest).epsilon(1e-12));
  const auto more = run_volperf("--db " + db + " frame --refit latest --train 13");
  CHECK(more.exit_code == 3);
  CHECK(more.err.find(db) != std::string::npos);
  CHECK(more.err.find("holds 12 training frames, fewer than --train 13") != std::string::npos);
  CHECK(std::count(more.err.begin(), more.err.end(), '\n') == 1);
  CHECK(volperf::test::read_file(db) == before);

  // Recomputed from the run's volume with the same pre-pass, the features are those stored: the same fit.
  const auto again = run_volperf("--db " + db + " --json frame --refit latest --recompute " + vol +
                                 " --form nonnegative --terms est_samples_ert --window 0");
  INFO(again.err);
  REQUIRE(again.exit_code == 0);
  const auto a = nlohmann::json::parse(again.out);
  REQUIRE(a["frames"].size() == 20);
  for (std::size_t i = 0; i < 20; ++i)
    for (const char* f : {"est_samples_ert", "footprint", "depth", "est_samples_y", "est_samples_busiest"})
      CHECK(a["frames"][i][f].get<double>() == Approx(j["frames"][i][f].get<double>()).epsilon(1e-12));
  CHECK(a["test_r2"].get<double>() == Approx(k["test_r2"].get<double>()).epsilon(1e-12));
  CHECK(a["settings"]["recomputed_features"]["probe"] == volperf::frame::default_probe_resolution);
  // The device's work-group schedule is stored with the run, and the recompute used it.
  const auto& schedule = j["settings"]["schedule"];
  CHECK(schedule["units"].get<unsigned>() >= 1);
  CHECK(schedule["group"].size() == 2);
  CHECK(schedule["dispatch"] == "pocl-chunks");  // PoCL's CPU device, the only device tests run on
  CHECK(a["settings"]["recomputed_features"]["schedule"] == schedule);
  CHECK(volperf::test::read_file(db) == before);
  CHECK(run_volperf("--db " + db + " frame --recompute " + vol).exit_code == 2);  // needs --refit

  // A stored schedule that cannot be read is bad input: one line naming the database, nothing written.
  {
    auto w = volperf::store::Database::open(db);
    w.exec("UPDATE run SET parameters = json_set(parameters, '$.schedule.dispatch', 'bogus') WHERE kind = 'frame'");
  }
  const std::string corrupted = volperf::test::read_file(db);
  const auto bad = run_volperf("--db " + db + " frame --refit latest --recompute " + vol);
  CHECK(bad.exit_code == 3);
  CHECK(bad.err.find(db) != std::string::npos);
  CHECK(bad.err.find("schedule") != std::string::npos);
  CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  CHECK(volperf::test::read_file(db) == corrupted);
}

TEST_CASE("volperf frame prints the summary, cost line and ablation as text", "[frame][cli]") {
  TempDir dir;
  const auto vol = write_phantom(dir);
  const auto r = run_volperf("--db " + dir.file("f.sqlite") + " frame --volume " + vol + quick + " --test 4 --form log --terms 'footprint,log(est_samples)'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("thesis OLS") != std::string::npos);
  CHECK(r.out.find("of the median frame") != std::string::npos);
  CHECK(r.out.find("ablation") != std::string::npos);
  CHECK(r.out.find("log(est_samples)") != std::string::npos);
}

TEST_CASE("volperf frame: bad options exit 2, bad volumes exit 3, and no database is created", "[frame][cli]") {
  TempDir dir;
  const auto vol = write_phantom(dir);
  const auto db = dir.file("untouched.sqlite");
  const std::string pre = "--db " + db + " frame --volume ";
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  volperf::test::write_file(dir.file("bad.nhdr"), "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4\nencoding: raw\n");
  const std::vector<Case> cases = {
      {pre + vol + " --sequence zigzag", 2, "--sequence"},
      {pre + vol + " --train 3", 2, "--train"},
      {pre + vol + " --test 1", 2, "--test"},
      {pre + vol + " --image 32", 2, "--image"},
      {pre + vol + " --image 0x0", 2, "--image"},
      {pre + vol + " --repeats 0", 2, "--repeats"},
      {pre + vol + " --probe 2", 2, "--probe"},
      {pre + vol + " --terms 'log(nonsense)'", 2, "unknown feature 'nonsense'"},
      {pre + vol + " --form cubic", 2, "--form"},
      {pre + vol + " --form nonnegative --terms 'log(footprint)'", 2, "plain amounts only"},
      {pre + vol + " --statistic mean", 2, "--statistic"},
      {pre + dir.file("missing.nhdr"), 3, "missing.nhdr"},
      {pre + dir.file("bad.nhdr"), 3, "bad.nhdr"},
      {"--db " + db + " frame", 2, "--volume"},
  };
  for (const auto& c : cases) {
    const auto r = run_volperf(c.args);
    INFO(c.args << "\n" << r.err);
    CHECK(r.exit_code == c.code);
    CHECK(r.err.find(c.message) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  CHECK_FALSE(std::filesystem::exists(db));
}

TEST_CASE("volperf frame --count-samples writes the kernel's counts, the packets' sample steps and the busiest unit's samples", "[frame][cli]") {
  TempDir dir;
  const auto vol = write_phantom(dir);
  const auto csv = dir.file("frames.csv");
  const auto r = run_volperf("--db " + dir.file("f.sqlite") + " --json frame --volume " + vol + quick +
                             " --test 6 --count-samples --csv " + csv);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  std::istringstream in(volperf::test::read_file(csv));
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
    if (!s.empty() && s.back() == ',') out.push_back("");
    return out;
  };
  const auto header = split(line);
  const auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    REQUIRE(it != header.end());
    return std::size_t(it - header.begin());
  };
  const std::size_t samples = column("counted_samples"), packets = column("counted_packet_samples");
  const std::size_t busiest = column("counted_samples_busiest"), estimate = column("est_samples_busiest"),
                    ert = column("est_samples_ert");
  int rows = 0, idle = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    REQUIRE(f.size() == header.size());
    const double s = std::stod(f[samples]), p = std::stod(f[packets]), b = std::stod(f[busiest]);
    INFO(line);
    // A packet steps for its longest ray: at least the lanes' own samples, at most 16 times them.
    CHECK(p >= s);
    CHECK(p <= 16 * s);
    idle += p > s;
    // The 32 x 24 image is one work-group (32 x 32 pixels on the packet kernel): one unit runs the whole
    // frame, so the busiest unit's samples times the units are the device's compute units times the
    // total, in the count and in the estimate alike.
    if (s > 0) {
      const double units = std::round(b / s);
      CHECK(units >= 1);
      CHECK(b == Approx(units * s).epsilon(1e-9));
      CHECK(std::stod(f[estimate]) == Approx(units * std::stod(f[ert])).epsilon(1e-5));
    }
    ++rows;
  }
  CHECK(rows == 18);
  CHECK(idle > 0);  // rays of one tile differ in length somewhere (the phantom's edges)
}
