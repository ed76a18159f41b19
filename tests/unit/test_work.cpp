// The work of a scene: the CPU brick-grid estimate (scene/work.hpp) against the kernel's own counters on
// generated boxes whose counts are known in closed form, the counted work the collector stores (schema 9)
// and the work model's folds.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/footprint.hpp"
#include "render/renderer.hpp"
#include "render_support.hpp"
#include "render_volumes.hpp"
#include "scene/camera.hpp"
#include "scene/work.hpp"
#include "support.hpp"

using namespace volperf;

namespace {

constexpr int image = 40;

// The kernel's counters for one frame (the packet kernel PoCL runs, as the collector's counting frame).
render::FrameCounters counted(const volume::Volume& v, const scene::RenderConfig& c) {
  render::Renderer renderer(test::render_session(), v);
  const auto frame = renderer.render(c, {.counters = true});
  REQUIRE(frame.counters);
  return *frame.counters;
}

// Probe rays at the image's own resolution: one per pixel, so rays and bricks are comparable one to one.
scene::Work estimated(const volume::Volume& v, const scene::RenderConfig& c) {
  return scene::estimate_work(v, {c}, image).work;
}

// Closed form of the kernel's samples without early termination or skipping: samples k = 0..floor(L / dt)
// along every ray that meets the box (L = its length inside [0, dims - 1]).
double box_samples(const volume::Volume& v, const scene::RenderConfig& c, double& rays) {
  const scene::Camera cam = scene::make_camera(c, v.dims, v.spacing);
  const double dt = cam.step_world(c.step);
  double samples = 0;
  rays = 0;
  for (int j = 0; j < c.height; ++j)
    for (int i = 0; i < c.width; ++i) {
      double t0 = 0, t1 = 0;
      if (!scene::intersect_box(cam.ray(i, j), v.dims, t0, t1)) continue;
      samples += std::floor((t1 - t0) / dt) + 1;
      ++rays;
    }
  return samples;
}

scene::RenderConfig config(const std::string& tf, bool ert) {
  scene::RenderConfig c = test::small_config(scene::Mode::Dvr, image);
  c.tf = scene::preset(tf);
  c.ert = ert;
  return c;
}

}  // namespace

TEST_CASE("work: a fully transparent box takes no samples, and the estimate says so", "[work]") {
  const auto v = test::make_volume({32, 32, 32}, [](double, double, double) { return 0.0; });
  const auto c = config("ramp", true);
  double rays = 0;
  box_samples(v, c, rays);
  const auto k = counted(v, c);
  const auto e = estimated(v, c);
  CHECK(k.samples == 0);
  CHECK(e.samples == 0);
  CHECK(double(k.rays) == Approx(rays).epsilon(0.01));
  CHECK(e.rays == Approx(double(k.rays)).epsilon(0.01));
  CHECK(k.bricks_skipped == k.bricks_visited);  // every brick a ray crosses is skipped
  CHECK(e.bricks_visited == Approx(double(k.bricks_visited)).epsilon(0.03));
  REQUIRE(k.working_set_bytes);
  CHECK(*k.working_set_bytes == 0);
  CHECK(e.working_set_bytes == 0);
}

TEST_CASE("work: a dense box without early termination takes floor(L / dt) + 1 samples per ray", "[work]") {
  const auto v = test::make_volume({32, 32, 32}, [](double, double, double) { return 0.8; });
  const auto c = config("ramp", false);
  double rays = 0;
  const double closed = box_samples(v, c, rays);
  const auto k = counted(v, c);
  const auto e = estimated(v, c);
  CHECK(double(k.samples) == Approx(closed).epsilon(0.005));
  CHECK(e.samples == Approx(double(k.samples)).epsilon(0.03));
  CHECK(e.rays == Approx(double(k.rays)).epsilon(0.01));
  CHECK(e.bricks_visited == Approx(double(k.bricks_visited)).epsilon(0.05));
  CHECK(k.bricks_skipped == 0);
  CHECK(e.bricks_skipped == 0);
  // The whole box is in view and every brick is crossed: the working set is the volume.
  REQUIRE(k.working_set_bytes);
  CHECK(*k.working_set_bytes == v.storage_bytes());
  CHECK(e.working_set_bytes == double(v.storage_bytes()));
}

// The estimate's brick segments hold a fractional number of samples (an average over the sample phase), so
// the sample that reaches the threshold may be a brick's last. The ray must stop there: carried on with its
// opacity past the threshold into a faint brick, it once added a large negative share of samples there, and
// a higher threshold could then take fewer samples than a lower one. A dense front slab one brick thick
// reaches the threshold near its back face; a faint region follows.
TEST_CASE("work: the estimated samples never fall as the termination threshold rises", "[work]") {
  const auto v = test::make_volume({64, 64, 64}, [](double, double, double z) { return z >= 47 ? 0.62 : 0.05; });
  for (const auto& [rx, ry] : std::vector<std::pair<double, double>>{{0, 0}, {10, 5}, {-20, 15}, {25, -30}}) {
    auto c = config("ramp", true);
    c.rotate_x_deg = rx;
    c.rotate_y_deg = ry;
    double last = 0;
    for (double threshold = 0.90; threshold < 0.9995; threshold += 0.0025) {
      c.ert_threshold = threshold;
      const double samples = estimated(v, c).samples;
      INFO("rotation " << rx << "," << ry << ", threshold " << threshold);
      CHECK(samples >= last);
      last = samples;
    }
    c.ert = false;
    CHECK(estimated(v, c).samples >= last);
  }
}

TEST_CASE("work: an opaque box stops every ray on its first sample, in its front bricks", "[work]") {
  const auto v = test::make_volume({32, 32, 32}, [](double, double, double) { return 1.0; });
  const auto c = config("opaque", true);
  double rays = 0;
  box_samples(v, c, rays);
  const auto k = counted(v, c);
  const auto e = estimated(v, c);
  CHECK(k.samples == k.rays);
  CHECK(k.rays_terminated_early == k.rays);
  CHECK(double(k.rays) == Approx(rays).epsilon(0.01));
  CHECK(e.samples == Approx(e.rays).epsilon(1e-9));
  CHECK(e.rays == Approx(double(k.rays)).epsilon(0.01));
  // The eye looks down -z from outside the z = 31 face: only the 2 x 2 bricks of the front layer are touched.
  REQUIRE(k.working_set_bytes);
  CHECK(*k.working_set_bytes == 4u * 16 * 16 * 16);
  CHECK(e.working_set_bytes == 4.0 * 16 * 16 * 16);
}

TEST_CASE("work: the estimate over a sequence is the mean of its frames", "[work]") {
  const auto v = test::sphere_volume(32, {15.5, 15.5, 15.5}, 10);
  auto a = config("ramp", true), b = config("soft", true);
  b.rotate_y_deg = 40;
  const auto ea = scene::estimate_work(v, {a}), eb = scene::estimate_work(v, {b}), both = scene::estimate_work(v, {a, b});
  CHECK(both.frames == 2);
  CHECK(both.work.samples == Approx(0.5 * (ea.work.samples + eb.work.samples)));
  CHECK(both.work.rays == Approx(0.5 * (ea.work.rays + eb.work.rays)));
  CHECK(both.estimate_ms > 0);
}

TEST_CASE("work: the brick grid's ranges are each brick's voxels with one voxel of apron on the high side", "[work]") {
  const auto v = test::random_volume({37, 20, 33}, 5);
  const auto g = scene::build_brick_grid(v, 8);
  REQUIRE(g.dims == std::array<std::uint32_t, 3>{5, 3, 5});
  for (std::uint32_t bz = 0; bz < g.dims[2]; ++bz)
    for (std::uint32_t by = 0; by < g.dims[1]; ++by)
      for (std::uint32_t bx = 0; bx < g.dims[0]; ++bx) {
        float lo = 1, hi = 0;
        for (std::uint32_t z = bz * 8; z <= std::min((bz + 1) * 8, v.dims[2] - 1); ++z)
          for (std::uint32_t y = by * 8; y <= std::min((by + 1) * 8, v.dims[1] - 1); ++y)
            for (std::uint32_t x = bx * 8; x <= std::min((bx + 1) * 8, v.dims[0] - 1); ++x)
              lo = std::min(lo, v.normalized(x, y, z)), hi = std::max(hi, v.normalized(x, y, z));
        const std::size_t i = g.index(bx, by, bz);
        CHECK(g.min[i] == Approx(lo).margin(1e-6));
        CHECK(g.max[i] == Approx(hi).margin(1e-6));
      }
  // The partition without apron: every voxel in exactly one brick.
  std::uint64_t voxels = 0;
  for (std::size_t i = 0; i < g.count(); ++i) voxels += g.voxels(i);
  CHECK(voxels == v.voxel_count());
}

TEST_CASE("volumes inspect --work reports the estimate, its options without --work are a usage error", "[work]") {
  test::TempDir dir;
  REQUIRE(test::run_volperf("volumes generate --kind sphere --dims 32 32 32 --out " + dir.path().string() + " --name s").exit_code == 0);
  const std::string file = dir.file("s.nhdr");
  const auto r = test::run_volperf("--json volumes inspect " + file + " --work --image 40x40 --tf opaque");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto w = nlohmann::json::parse(r.out)["work"];
  CHECK(w["frames"] == 1);
  CHECK(w["rays"].get<double>() > 0);
  CHECK(w["rays"].get<double>() <= 40 * 40);
  CHECK(w["samples"].get<double>() > 0);
  CHECK(w["working_set_bytes"].get<double>() <= 32 * 32 * 32);
  CHECK(w["estimate_ms"].get<double>() >= 0);
  // The sampling density of render's default camera (90 degrees, 2 half-extents) over 40 rows.
  const scene::RenderConfig defaults;
  CHECK(w["voxels_per_pixel"].get<double>() ==
        Approx(voxels_per_pixel({32, 32, 32}, {1, 1, 1}, defaults.fov_y_deg, defaults.distance, 40)).epsilon(1e-12));
  const auto seq = nlohmann::json::parse(
      test::run_volperf("--json volumes inspect " + file + " --work --collect-sequence --configs 3 --image 40x40").out)["work"];
  CHECK(seq["frames"] == 3);
  const auto bad = test::run_volperf("volumes inspect " + file + " --image 40x40");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Catch::Contains("need --work"));
}
