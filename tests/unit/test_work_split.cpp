// The work of a sort-last split's parts (scene/work_split.hpp): one part is the whole estimate exactly,
// the parts' samples add up to the whole volume's without early ray termination, and a transparent part
// takes no samples. CPU only, on generated volumes.
#include <catch2/catch.hpp>
#include <cmath>

#include "render_volumes.hpp"
#include "scene/sequence.hpp"
#include "scene/split.hpp"
#include "scene/work_split.hpp"
#include "volume/generate.hpp"

using namespace volperf;

namespace {

std::vector<scene::RenderConfig> frames(bool ert) {
  auto seq = scene::configuration_sequence({.count = 6, .seed = 3, .width = 64, .height = 64});
  for (auto& c : seq) c.ert = ert && c.ert;
  return seq;
}

}  // namespace

TEST_CASE("split work: one part is the whole volume's estimate exactly", "[work][split]") {
  const volume::Volume v = volume::generate("cloud", {48, 40, 36}, 7);
  const auto f = frames(true);
  const scene::WorkEstimate whole = scene::estimate_work(v, f);
  const auto split = scene::estimate_split_work(v, scene::kd_split(v.dims, 1), f);
  REQUIRE(split.parts.size() == 1);
  REQUIRE(split.parts[0].per_frame.size() == whole.per_frame.size());
  for (std::size_t i = 0; i < whole.per_frame.size(); ++i) {
    const auto &a = whole.per_frame[i], &b = split.parts[0].per_frame[i];
    CHECK(a.samples == b.samples);
    CHECK(a.rays == b.rays);
    CHECK(a.bricks_visited == b.bricks_visited);
    CHECK(a.working_set_bytes == b.working_set_bytes);
  }
}

TEST_CASE("split work: without early termination the parts' samples add up to the whole volume's", "[work][split]") {
  // 65 voxels: the planes fall on multiples of 16, so the parts' bricks are the whole volume's bricks.
  const volume::Volume v = volume::generate("cloud", {65, 65, 65}, 11);
  const auto f = frames(false);
  const scene::WorkEstimate whole = scene::estimate_work(v, f);
  for (int n : {2, 4, 8}) {
    INFO(n << " parts");
    const auto split = scene::estimate_split_work(v, scene::kd_split(v.dims, n), f);
    REQUIRE(split.parts.size() == std::size_t(n));
    for (std::size_t i = 0; i < f.size(); ++i) {
      double samples = 0, rays = 0;
      for (const auto& p : split.parts) samples += p.per_frame[i].samples, rays += p.per_frame[i].rays;
      INFO("frame " << i);
      REQUIRE(whole.per_frame[i].samples > 0);
      CHECK(samples == Approx(whole.per_frame[i].samples).epsilon(1e-9));
      // A ray meets every part it crosses: at least as many part rays as whole ones.
      CHECK(rays >= whole.per_frame[i].rays);
    }
  }
}

TEST_CASE("split work: a transparent part takes no samples and the rest of the volume keeps its own ERT", "[work][split]") {
  // x <= 32 is empty (the ghost plane x = 32 included), the rest a dense cloud.
  const volume::Volume v = test::make_volume({64, 48, 48}, [](double x, double y, double z) {
    return x <= 32 ? 0.0 : 0.3 + 0.4 * std::fabs(std::sin(0.3 * y + 0.2 * z));
  });
  const auto split = scene::kd_split(v.dims, 2);
  REQUIRE(split.parts[0].hi[0] == 32);  // the split is along x at the aligned plane
  // The default frame (ramp transfer function: value 0 is transparent), seen from several sides.
  std::vector<scene::RenderConfig> f;
  for (double ry : {0.0, 60.0, 150.0, 250.0}) {
    scene::RenderConfig c;
    c.width = c.height = 64;
    c.rotate_y_deg = ry;
    c.rotate_x_deg = 20;
    f.push_back(c);
  }
  const auto work = scene::estimate_split_work(v, split, f);
  for (std::size_t i = 0; i < f.size(); ++i) {
    INFO("frame " << i);
    CHECK(work.parts[0].per_frame[i].samples == 0);
    CHECK(work.parts[0].per_frame[i].working_set_bytes == 0);
    CHECK(work.parts[1].per_frame[i].samples > 0);
  }
  // A part placed in the whole volume sees the whole volume's camera: its rays are a share of the image.
  CHECK(work.parts[1].work.rays < scene::estimate_work(v, f).work.rays);
}

TEST_CASE("split work: a part outside the volume or a split of other dimensions is refused", "[work][split]") {
  const volume::Volume v = volume::generate("sphere", {32, 32, 32}, 1);
  CHECK_THROWS_AS(scene::estimate_split_work(v, scene::kd_split({40, 32, 32}, 2), frames(true)), std::invalid_argument);
  scene::SplitPart outside;
  outside.lo = {0, 0, 0};
  outside.hi = {32, 31, 31};
  CHECK_THROWS_AS(scene::extract_part(v, outside), std::invalid_argument);
}
