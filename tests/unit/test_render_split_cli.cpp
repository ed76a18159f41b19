// volperf render --split through the command line: the split object's keys (the planner's benchmark script
// reads them), its arithmetic, the composite against the unsplit frame, and bad values.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support.hpp"
#include "volume/generate.hpp"
#include "volume/io.hpp"

using volperf::test::run_volperf;
using volperf::test::TempDir;

TEST_CASE("volperf render --split N --json: per part time and work, imbalance, compositing, error", "[render][cli][split]") {
  TempDir dir;
  const auto vol = volperf::volume::write_volume_set(volperf::volume::generate("phantom", {40, 32, 24}, 2),
                                                     dir.path().string(), "phantom").nhdr;
  for (int n : {1, 4}) {
    INFO(n << " parts");
    const auto r = run_volperf("--json render " + vol + " --image 40x32 --frames 3 --warmup 0 --rotate 15,30 --split " +
                               std::to_string(n) + " --compare-reference");
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(r.out);
    const auto& s = j["split"];
    CHECK(s["parts"] == n);
    REQUIRE(s["part"].size() == std::size_t(n));
    double slowest = 0, mean = 0;
    std::uint64_t voxels = 0;
    for (const auto& p : s["part"]) {
      for (const char* key : {"index", "lo", "hi", "voxels", "bytes", "kernel_ms", "rays", "samples", "bricks_visited",
                              "working_set_bytes"})
        CHECK(p.contains(key));
      slowest = std::max(slowest, p["kernel_ms"].get<double>());
      mean += p["kernel_ms"].get<double>() / n;
      voxels += p["voxels"].get<std::uint64_t>();
      CHECK(p["kernel_ms"].get<double>() > 0);
    }
    CHECK(voxels >= 40u * 32 * 24);
    CHECK(s["slowest_ms"].get<double>() == slowest);
    CHECK(s["part"][s["slowest_part"].get<std::size_t>()]["kernel_ms"].get<double>() == slowest);
    CHECK(s["mean_part_ms"].get<double>() == Approx(mean));
    CHECK(s["imbalance"].get<double>() == Approx(slowest / mean));
    CHECK(s["frame_ms"].get<double>() == Approx(slowest + s["composite_ms"].get<double>()));
    CHECK(s["composite_ms"].get<double>() >= 0);
    if (n == 1) {
      CHECK(s["image_rmse_vs_unsplit"].get<double>() == 0.0);
      CHECK(s["part"][0]["samples"] == j["samples_per_frame"]);
    } else {
      CHECK(s["image_rmse_vs_unsplit"].get<double>() < 1e-3);
    }
  }
  const auto human = run_volperf("render " + vol + " --image 24x24 --frames 1 --warmup 0 --split 2");
  INFO(human.err);
  REQUIRE(human.exit_code == 0);
  CHECK(human.out.find("split into 2 parts") != std::string::npos);
  CHECK(human.out.find("imbalance") != std::string::npos);
  for (const char* bad : {" --split 3", " --split -2", " --split 2 --sweep step"}) {
    INFO(bad);
    CHECK(run_volperf("render " + vol + " --image 24x24 --frames 1" + bad).exit_code == 2);
  }
}
