// Camera geometry, rotation, invalid frames, brick visibility and memory accounting.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "scene/bricks.hpp"
#include "render/renderer.hpp"
#include "render_support.hpp"
#include "render_volumes.hpp"
#include "volume/generate.hpp"

using namespace volperf;
using scene::Mode;

namespace {

struct Silhouette {
  double area = 0, cx = 0, cy = 0, xmin = 1e9, xmax = -1e9;
};

Silhouette silhouette(const render::Image& image) {
  Silhouette s;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.pixel(x, y)[3] > 0.5f) {
        s.area += 1;
        s.cx += x + 0.5;
        s.cy += y + 0.5;
        s.xmin = std::min(s.xmin, x + 0.0);
        s.xmax = std::max(s.xmax, x + 1.0);
      }
  s.cx /= s.area;
  s.cy /= s.area;
  return s;
}

}  // namespace

TEST_CASE("a centred sphere renders with the radius perspective projection gives it", "[render]") {
  const std::uint32_t n = 64;
  const double c = (n - 1) / 2.0, radius = 16;
  const auto vol = test::sphere_volume(n, {c, c, c}, radius);
  render::Renderer renderer(test::render_session(), vol);
  auto cfg = test::small_config(Mode::Iso, 96);
  cfg.iso_value = 0.5;
  for (double rot : {0.0, 70.0}) {  // a centred sphere looks the same from every orbit position
    cfg.rotate_y_deg = rot;
    cfg.rotate_x_deg = rot / 2;
    const auto s = silhouette(renderer.render(cfg).image);
    // Eye at distance 2 half-extents = 63 voxels; silhouette half-angle asin(r / D); 90 degree FOV
    // maps tan 45 = 1 to half the image height.
    const double distance = 2 * c;
    const double expected = std::tan(std::asin(radius / distance)) * cfg.height / 2;
    INFO("rotation " << rot);
    CHECK(std::sqrt(s.area / std::numbers::pi) == Approx(expected).margin(0.6));
    CHECK(s.cx == Approx(cfg.width / 2.0).margin(0.3));
    CHECK(s.cy == Approx(cfg.height / 2.0).margin(0.3));
  }
}

TEST_CASE("an off-centre sphere lands where the orbit puts it", "[render]") {
  // Sphere at world (0, 0, +12) (towards the unrotated eye); orbiting 90 degrees about y puts the eye
  // on +x, looking down -x with +z on the left of the image. DVR (opaque TF) and iso mode agree.
  const std::uint32_t n = 64;
  const double c = (n - 1) / 2.0, radius = 8, offset = 12;
  const auto vol = test::sphere_volume(n, {c, c, c + offset}, radius);
  for (Mode mode : {Mode::Iso, Mode::Dvr}) {
    render::Renderer renderer(test::render_session(), vol);
    auto cfg = test::small_config(mode, 96);
    cfg.rotate_y_deg = 90;
    cfg.tf = scene::preset("opaque");
    const auto s = silhouette(renderer.render(cfg).image);
    // Independent pinhole maths: the sphere's centre is at angle alpha left of the axis and its
    // silhouette spans alpha -/+ theta; image x = W/2 (1 + tan(angle)) for a 90 degree FOV.
    const double distance = 2 * c;
    const double alpha = std::atan(offset / distance);
    const double theta = std::asin(radius / std::hypot(offset, distance));
    const double left = cfg.width / 2.0 * (1 - std::tan(alpha + theta));
    const double right = cfg.width / 2.0 * (1 - std::tan(alpha - theta));
    INFO(scene::to_string(mode));
    CHECK(s.xmin == Approx(left).margin(1.0));
    CHECK(s.xmax == Approx(right).margin(1.0));
    CHECK(s.cy == Approx(cfg.height / 2.0).margin(0.3));
  }
}

TEST_CASE("rotating by 360 degrees returns the same image", "[render]") {
  const auto vol = test::wavy_volume({32, 28, 24});
  render::Renderer renderer(test::render_session(), vol);
  auto c = test::small_config(Mode::Dvr, 40);
  c.rotate_x_deg = 10;
  c.rotate_y_deg = 25;
  const auto a = renderer.render(c);
  c.rotate_x_deg += 360;
  c.rotate_y_deg -= 360;
  const auto b = renderer.render(c);
  CHECK(test::diff(a.image, b.image).max < 1e-4);
  c.rotate_y_deg += 90;  // and a real rotation does change it
  CHECK(test::diff(a.image, renderer.render(c).image).rmse > 0.01);
}

TEST_CASE("a frame with NaN is reported invalid", "[render]") {
  const auto vol = test::wavy_volume({16, 16, 16});
  for (int packet : {16, 0}) {
    render::Renderer renderer(test::render_session(), vol);
    renderer.packet = packet;
    auto c = test::small_config(Mode::Dvr, 16);
    REQUIRE(renderer.render(c).valid);
    c.tf = scene::TransferFunction("broken", {{0, 1, 1, 1, NAN}, {1, 1, 1, 1, NAN}});
    const auto f = renderer.render(c);
    INFO("packet " << packet);
    CHECK_FALSE(f.valid);
    CHECK_THAT(f.invalid_reason, Catch::Contains("NaN"));
  }
}

TEST_CASE("brick ranges include the voxels a sample reads and visibility follows the configuration", "[render]") {
  const auto vol = test::random_volume({21, 18, 17}, 3);
  const auto grid = scene::build_brick_grid(vol, 8);
  CHECK(grid.dims == std::array<std::uint32_t, 3>{3, 3, 3});
  // Brute force: the brick's sample region [8b, 8b + 8) reads voxels 8b .. 8b + 8 (clipped).
  for (std::uint32_t bz = 0; bz < 3; ++bz)
    for (std::uint32_t by = 0; by < 3; ++by)
      for (std::uint32_t bx = 0; bx < 3; ++bx) {
        float lo = 1, hi = 0;
        for (std::uint32_t z = bz * 8; z <= std::min(bz * 8 + 8, 16u); ++z)
          for (std::uint32_t y = by * 8; y <= std::min(by * 8 + 8, 17u); ++y)
            for (std::uint32_t x = bx * 8; x <= std::min(bx * 8 + 8, 20u); ++x) {
              lo = std::min(lo, vol.normalized(x, y, z));
              hi = std::max(hi, vol.normalized(x, y, z));
            }
        const auto i = grid.index(bx, by, bz);
        CHECK(grid.min[i] == Approx(lo));
        CHECK(grid.max[i] == Approx(hi));
      }

  // A sphere: with an opaque TF (alpha > 0 from 0.5) a brick is visible exactly when it reaches 0.5.
  const auto sphere = test::sphere_volume(48, {23.5, 23.5, 23.5}, 12);
  const auto sg = scene::build_brick_grid(sphere, 8);
  auto c = test::small_config(Mode::Dvr);
  c.brick_size = 8;
  c.tf = scene::preset("opaque");
  const auto visible = scene::brick_visibility(sg, c);
  std::size_t shown = 0;
  for (std::size_t i = 0; i < sg.count(); ++i) {
    if (sg.max[i] >= 0.5f) CHECK(visible[i]);
    if (sg.max[i] < 0.49f) CHECK_FALSE(visible[i]);
    shown += visible[i];
  }
  CHECK(shown > 8);
  CHECK(shown < sg.count());
  c.mode = Mode::Iso;  // iso: the range must contain the iso value, so the solid core is invisible too
  c.iso_value = 0.5;
  const auto iso = scene::brick_visibility(sg, c);
  for (std::size_t i = 0; i < sg.count(); ++i) CHECK(bool(iso[i]) == (sg.min[i] <= 0.5f && sg.max[i] >= 0.5f));
  c.mode = Mode::Mip;
  c.noise_threshold = 0.99;  // MIP: only bricks reaching the threshold
  const auto mip = scene::brick_visibility(sg, c);
  for (std::size_t i = 0; i < sg.count(); ++i) CHECK(bool(mip[i]) == (sg.max[i] >= 0.99f));
}

TEST_CASE("visibility is rebuilt only when the transfer function or threshold changes", "[render]") {
  const auto vol = test::wavy_volume({24, 24, 24});
  render::Renderer renderer(test::render_session(), vol);
  auto c = test::small_config(Mode::Dvr, 16);
  renderer.render(c);
  const auto builds = renderer.visibility_builds();
  for (double r : {5.0, 10.0, 15.0}) {
    c.rotate_y_deg = r;
    c.distance = 1.5 + r / 10;
    renderer.render(c);
  }
  CHECK(renderer.visibility_builds() == builds);
  c.tf = scene::preset("bone");
  renderer.render(c);
  CHECK(renderer.visibility_builds() == builds + 1);
  c.noise_threshold = 0.3;
  renderer.render(c);
  CHECK(renderer.visibility_builds() == builds + 2);
  c.rotate_x_deg = 45;
  renderer.render(c);
  CHECK(renderer.visibility_builds() == builds + 2);
}

TEST_CASE("device memory is accounted for", "[render]") {
  const auto vol = test::wavy_volume({24, 20, 16});
  render::Renderer renderer(test::render_session(), vol);
  auto c = test::small_config(Mode::Dvr, 32);
  renderer.render(c);
  const auto m = renderer.memory();
  const int lanes = renderer.packet_width(c);
  // The layout's bytes per voxel (CPU default: y-pairs, 2 per uint8 voxel) and 8 bytes of padding.
  const auto path = renderer.volume_path(c);
  CHECK(m.volume == vol.voxel_count() * std::uint64_t(render::bytes_per_voxel(path, vol.storage)) + 8);
  CHECK(m.image == 32u * 32u * 16u);
  // The packet kernel evaluates the default ramp from its segments (16 floats, render/layout.hpp); with
  // the table its entries are unorm16 RGBA, the scalar kernel's float RGBA.
  const bool segments = renderer.tf_path(c) == render::TfPath::Segments;
  CHECK(segments == (lanes > 0));
  CHECK(m.transfer_function == (segments ? render::kernel_tf_segments(c.tf).values.size() * 4u : 4096u * 16u));
  auto half = c;
  half.step = 0.5;  // the table: the opacity correction is in its entries
  renderer.render(half);
  CHECK(renderer.memory().transfer_function == 4096u * (lanes ? 8u : 16u));
  CHECK(m.bricks == renderer.brick_grid(1, 16).count() * 4);
  CHECK(m.total() == m.volume + m.bricks + m.image + m.transfer_function + m.counters);
}

TEST_CASE("the generated sphere volume renders at its geometric size", "[render]") {
  // volume::generate("sphere"): value 1 within 0.4 x the smallest extent of the centre, else 0; the 0.5
  // iso-surface of the trilinear field lies within half a voxel of that radius.
  const auto vol = volume::generate("sphere", {50, 50, 50}, 0);
  const double radius = volume::sphere_radius_voxels(vol.dims), distance = 49.0;  // 2 half-extents
  render::Renderer renderer(test::render_session(), vol);
  auto cfg = test::small_config(Mode::Iso, 80);
  const auto s = silhouette(renderer.render(cfg).image);
  const double expected = std::tan(std::asin(radius / distance)) * cfg.height / 2;
  const double per_voxel = std::tan(std::asin((radius + 0.5) / distance)) * cfg.height / 2 - expected;
  CHECK(std::sqrt(s.area / std::numbers::pi) == Approx(expected).margin(per_voxel + 0.5));
  CHECK(s.cx == Approx(40.0).margin(0.3));
  CHECK(s.cy == Approx(40.0).margin(0.3));
}
