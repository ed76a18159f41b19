// Early ray termination and empty-space skipping: they must save samples and (almost) not change images.
#include <catch2/catch.hpp>

#include "scene/camera.hpp"
#include "render/reference.hpp"
#include "render/renderer.hpp"
#include "render_support.hpp"
#include "render_volumes.hpp"

using namespace volperf;
using scene::Mode;

namespace {

// Skipping takes the same samples as not skipping wherever they can contribute, so images agree to float
// rounding; early termination drops at most (1 - threshold) of each pixel's opacity.
constexpr double kEssMax = 1e-5;

render::FrameResult frame(render::Renderer& r, scene::RenderConfig c, bool ert, bool ess) {
  c.ert = ert;
  c.ess = ess;
  return r.render(c, {.counters = true});
}

std::size_t centre_pixel(const scene::RenderConfig& c) { return std::size_t(c.height / 2) * c.width + c.width / 2; }

}  // namespace

TEST_CASE("skipping leaps over empty space inside the volume, not only in front of it", "[render]") {
  // A hollow shell: a ray through the centre crosses shell, about 40 voxels of empty interior, shell.
  const auto vol = test::shell_volume(64, 20, 24);
  for (int packet : {16, 0}) {
    render::Renderer renderer(test::render_session(), vol);
    renderer.packet = packet;
    auto c = test::small_config(Mode::Dvr, 32);
    c.tf = scene::preset("soft");  // faint: rays cross the whole shell without terminating
    c.brick_size = 8;
    INFO("packet " << packet);
    const auto all = frame(renderer, c, false, false);
    const auto skip = frame(renderer, c, false, true);
    const auto d = test::diff(all.image, skip.image);
    INFO(d.describe());
    CHECK(d.max < kEssMax);
    CHECK(skip.counters->samples < all.counters->samples / 2);
    CHECK(skip.counters->bricks_skipped > 0);
    CHECK(all.counters->bricks_skipped == 0);
    // The centre ray: without skipping it samples the whole diameter (~63); with skipping only the
    // bricks the shell passes through, so the empty interior (bricks fully inside radius 20) is left out.
    const auto i = centre_pixel(c);
    CHECK(all.samples_per_pixel[i] >= 60);
    CHECK(skip.samples_per_pixel[i] <= all.samples_per_pixel[i] - 20);
    CHECK(skip.samples_per_pixel[i] >= 8);  // but the shell itself is sampled
  }
}

TEST_CASE("skipping does not change any mode's image and saves samples", "[render]") {
  const auto shell = test::shell_volume(48, 14, 18);
  for (Mode mode : {Mode::Dvr, Mode::Mip, Mode::Los, Mode::Iso}) {
    render::Renderer renderer(test::render_session(), shell);
    auto c = test::small_config(mode, 32);
    c.rotate_y_deg = 30;
    c.rotate_x_deg = -15;
    c.brick_size = 8;
    c.noise_threshold = 0.1;
    c.iso_value = 0.4;
    INFO(scene::to_string(mode));
    const auto all = frame(renderer, c, false, false);
    const auto skip = frame(renderer, c, false, true);
    const auto d = test::diff(all.image, skip.image);
    INFO(d.describe());
    CHECK(d.max < kEssMax);
    CHECK(test::coverage(all.image) > 0.1);
    CHECK(skip.counters->samples < all.counters->samples);
  }
}

TEST_CASE("early ray termination changes the image by at most the remaining transparency", "[render]") {
  const auto vol = test::wavy_volume({40, 40, 40});
  for (int packet : {16, 0}) {
    render::Renderer renderer(test::render_session(), vol);
    renderer.packet = packet;
    auto c = test::small_config(Mode::Dvr, 32);
    c.tf = scene::preset("bone");  // nearly opaque: most rays terminate
    c.ert_threshold = 0.95;
    INFO("packet " << packet);
    const auto full = frame(renderer, c, false, true);
    const auto ert = frame(renderer, c, true, true);
    const auto d = test::diff(full.image, ert.image);
    INFO(d.describe());
    CHECK(d.max <= 1.0 - c.ert_threshold + 1e-4);
    CHECK(ert.counters->rays_terminated_early > ert.counters->rays / 4);
    CHECK(full.counters->rays_terminated_early == 0);
    CHECK(ert.counters->samples < full.counters->samples * 3 / 4);
  }
}

TEST_CASE("MIP and line-of-sight stop only where the image cannot change", "[render]") {
  // A solid block at the volume's maximum: MIP rays stop on reaching it, LOS rays once saturated.
  const auto vol = test::make_volume({32, 32, 32}, [](double x, double y, double z) {
    return (x > 8 && x < 24 && y > 8 && y < 24 && z > 4) ? 1.0 : 0.3;
  });
  for (Mode mode : {Mode::Mip, Mode::Los}) {
    render::Renderer renderer(test::render_session(), vol);
    auto c = test::small_config(mode, 32);
    c.los_scale = 4;
    INFO(scene::to_string(mode));
    const auto full = frame(renderer, c, false, true);
    const auto ert = frame(renderer, c, true, true);
    CHECK(test::diff(full.image, ert.image).max < 1e-5);
    CHECK(ert.counters->rays_terminated_early > 0);
    CHECK(ert.counters->samples < full.counters->samples);
  }
}

TEST_CASE("the sample counter counts every sample from box entry to exit", "[render]") {
  const auto vol = test::wavy_volume({24, 20, 16});
  render::Renderer renderer(test::render_session(), vol);
  auto c = test::small_config(Mode::Mip, 24);
  c.rotate_y_deg = 41;
  c.step = 0.7;
  c.ert = c.ess = false;
  const auto f = renderer.render(c, {.counters = true});
  // The same count from the camera maths in double precision.
  const auto cam = scene::make_camera(c, vol.dims, vol.spacing);
  std::uint64_t expected = 0, rays = 0;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      double t0, t1;
      if (!scene::intersect_box(cam.ray(x, y), vol.dims, t0, t1)) continue;
      expected += std::uint64_t(std::floor((t1 - t0) / cam.step_world(c.step))) + 1;
      ++rays;
    }
  CHECK(f.counters->rays == rays);
  CHECK(double(f.counters->samples) == Approx(double(expected)).epsilon(0.005));
}
