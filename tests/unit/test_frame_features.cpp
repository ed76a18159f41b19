// Per-frame features of the prediction pre-pass: deterministic, geometrically right, cheap by construction,
// and their sample estimate agrees with what the real kernel counts.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <tuple>

#include "frame/measure.hpp"
#include "render/renderer.hpp"
#include "render_support.hpp"
#include "volume/generate.hpp"

using namespace volperf;
using frame::FeatureProbe;

namespace {

scene::RenderConfig sphere_config(int size, int brick) {
  scene::RenderConfig c = test::small_config(scene::Mode::Dvr, size);
  c.tf = scene::preset("opaque");
  c.brick_size = brick;
  return c;
}

// Share of the image covered by the disc a sphere of `radius` voxels projects to (pinhole, square image).
double disc_fraction(const scene::RenderConfig& c, double radius, double half_extent) {
  const double d = c.distance * half_extent;
  const double r_px = std::tan(std::asin(std::min(1.0, radius / d))) / std::tan(c.fov_y_deg * std::numbers::pi / 360) * c.height / 2;
  return std::numbers::pi * r_px * r_px / (double(c.width) * c.height);
}

}  // namespace

TEST_CASE("frame features: a sphere's footprint lies between its projected disc and the disc of its brick hull", "[frame]") {
  const auto vol = volume::generate("sphere", {64, 64, 64}, 0);
  const double r = volume::sphere_radius_voxels(vol.dims), half = 31.5;
  for (int brick : {2, 4, 8}) {
    scene::RenderConfig c = sphere_config(64, brick);
    const scene::BrickGrid grid = scene::build_brick_grid(vol, brick);
    FeatureProbe probe(vol, grid, 64);
    const auto visible = scene::brick_visibility(grid, c);
    for (double rx : {0.0, 37.0, 90.0}) {
      c.rotate_x_deg = rx;
      c.rotate_y_deg = 2 * rx + 10;
      const auto f = probe.compute(c, visible).features;
      INFO("brick " << brick << " rotation " << rx << " footprint " << f[frame::Footprint]);
      // Visible bricks hold every voxel of the sphere and reach at most a brick diagonal (plus the apron) beyond it.
      CHECK(f[frame::Footprint] >= disc_fraction(c, r - 1, half) - 0.01);
      CHECK(f[frame::Footprint] <= disc_fraction(c, r + std::sqrt(3.0) * brick + 1, half) + 0.01);
    }
  }
}

TEST_CASE("frame features: depth grows and footprint shrinks with distance, zoom in, the image fills", "[frame]") {
  const auto vol = volume::generate("sphere", {48, 48, 48}, 0);
  const scene::BrickGrid grid = scene::build_brick_grid(vol, 8);
  FeatureProbe probe(vol, grid, 32);
  scene::RenderConfig c = sphere_config(48, 8);
  const auto visible = scene::brick_visibility(grid, c);
  double last_depth = 0, last_footprint = 2;
  for (double d : {1.8, 2.5, 3.5, 5.0}) {
    c.distance = d;
    const auto f = probe.compute(c, visible).features;
    CHECK(f[frame::Depth] > last_depth);
    CHECK(f[frame::Footprint] < last_footprint);
    CHECK(f[frame::Depth] > 0);
    CHECK(f[frame::Depth] < 1);
    last_depth = f[frame::Depth];
    last_footprint = f[frame::Footprint];
  }
}

// Each sample counts once per axis with the share of its ray's unit direction along that axis, so for a
// narrow field of view the three direction features pick out the axis the camera looks along.
TEST_CASE("frame features: the direction-weighted samples follow the view's axis", "[frame]") {
  const auto vol = volume::generate("sphere", {48, 48, 48}, 0);
  const scene::BrickGrid grid = scene::build_brick_grid(vol, 8);
  FeatureProbe probe(vol, grid, 32);
  scene::RenderConfig c = sphere_config(48, 8);
  c.tf = scene::preset("soft");  // translucent: long rays through the ball
  c.fov_y_deg = 20;
  c.distance = 6;
  const auto visible = scene::brick_visibility(grid, c);
  // rotate_y 90 turns the eye from +z to +x; rotate_x -90 from +z to +y.
  const std::vector<std::tuple<double, double, int>> views{{0, 0, frame::EstSamplesZ}, {0, 90, frame::EstSamplesX},
                                                           {-90, 0, frame::EstSamplesY}};
  for (const auto& [rx, ry, axis] : views) {
    c.rotate_x_deg = rx;
    c.rotate_y_deg = ry;
    const auto f = probe.compute(c, visible).features;
    INFO("rotation " << rx << "," << ry);
    REQUIRE(f[frame::EstSamplesErt] > 0);
    // |d| <= 1 per axis, and the three shares of a unit vector add up to between 1 and sqrt(3).
    const double sum = f[frame::EstSamplesX] + f[frame::EstSamplesY] + f[frame::EstSamplesZ];
    CHECK(sum >= f[frame::EstSamplesErt] * (1 - 1e-12));
    CHECK(sum <= f[frame::EstSamplesErt] * std::sqrt(3.0));
    CHECK(f[axis] == Approx(f[frame::EstSamplesErt]).epsilon(0.02));  // within 10 degrees of the axis
    for (int other : {frame::EstSamplesX, frame::EstSamplesY, frame::EstSamplesZ})
      if (other != axis) CHECK(f[other] < 0.2 * f[frame::EstSamplesErt]);
  }
}

TEST_CASE("frame features: a transfer function that shows nothing gives zero footprint, depth and samples", "[frame]") {
  const auto vol = volume::generate("phantom", {48, 48, 48}, 3);
  const scene::BrickGrid grid = scene::build_brick_grid(vol, 16);
  FeatureProbe probe(vol, grid, 32);
  scene::RenderConfig c = test::small_config(scene::Mode::Dvr, 40);
  c.tf = scene::TransferFunction("empty", {{0, 1, 1, 1, 0}, {1, 1, 1, 1, 0}});
  const auto visible = scene::brick_visibility(grid, c);
  const auto p = probe.compute(c, visible);
  CHECK(p.features[frame::Footprint] == 0);
  CHECK(p.features[frame::Depth] == 0);
  CHECK(p.features[frame::EstSamples] == 0);
  CHECK(p.features[frame::EstSamplesErt] == 0);
  CHECK(p.features[frame::VisibleFraction] == 0);
  CHECK(p.features[frame::Alpha] == 0);
  CHECK(p.features[frame::EstBrickSteps] > 0);  // the kernel still walks the bricks of every ray in the box
}

TEST_CASE("frame features: deterministic, and the pre-pass does a bounded, counted amount of work", "[frame]") {
  const auto vol = volume::generate("phantom", {64, 48, 40}, 5);
  const scene::BrickGrid grid = scene::build_brick_grid(vol, 16);
  FeatureProbe probe(vol, grid, 32);
  scene::RenderConfig c = test::small_config(scene::Mode::Dvr, 64);
  c.width = 96;
  c.rotate_x_deg = 20;
  c.rotate_y_deg = 70;
  const auto visible = scene::brick_visibility(grid, c);
  const auto a = probe.compute(c, visible), b = probe.compute(c, visible);
  CHECK(a.features == b.features);
  CHECK(probe.tf_updates() == 1);  // the per-brick opacities are rebuilt only when the function changes
  CHECK(probe.probe_size(96, 64) == std::array<int, 2>{32, 21});
  CHECK(a.work.rays == 32 * 21);
  // A ray crosses at most one brick per brick-grid plane it passes.
  const std::uint64_t planes = grid.dims[0] + grid.dims[1] + grid.dims[2];
  CHECK(a.work.brick_steps <= a.work.rays * planes);
  CHECK(a.work.brick_steps > 0);
  // The work does not depend on the image size: the pre-pass resolution is fixed.
  c.width = 960;
  c.height = 640;
  CHECK(probe.compute(c, visible).work.rays == 32 * 21);
  c.tf = scene::preset("bone");
  probe.compute(c, scene::brick_visibility(grid, c));
  CHECK(probe.tf_updates() == 2);
}

TEST_CASE("frame features: the sample estimate matches the real kernel's sample counter", "[frame]") {
  auto& session = test::render_session();
  const auto vol = volume::generate("phantom", {64, 64, 64}, 2);
  render::Renderer renderer(session, vol);
  FeatureProbe probe(renderer.rendered_volume(1), renderer.brick_grid(1, 16), 48);
  scene::RenderConfig c = test::small_config(scene::Mode::Dvr, 96);
  c.tf = scene::preset("soft");
  for (double ry : {0.0, 50.0, 130.0}) {
    c.rotate_y_deg = ry;
    c.rotate_x_deg = ry / 3;
    c.ert = false;
    const auto f = frame::probe_frame(renderer, probe, c).features;
    const double counted = double(renderer.render(c, {.counters = true}).counters->samples) / 1e6;
    INFO("rotation " << ry << ": estimated " << f[frame::EstSamples] << " M, counted " << counted << " M");
    CHECK(f[frame::EstSamples] == Approx(counted).epsilon(0.05));
    // With early termination the kernel takes fewer samples, and so does the estimate.
    c.ert = true;
    c.tf = scene::preset("bone");
    const auto g = frame::probe_frame(renderer, probe, c).features;
    const double counted_ert = double(renderer.render(c, {.counters = true}).counters->samples) / 1e6;
    INFO("bone with ERT: estimated " << g[frame::EstSamplesErt] << " M, counted " << counted_ert << " M");
    CHECK(g[frame::EstSamplesErt] <= g[frame::EstSamples]);
    CHECK(g[frame::EstSamplesErt] == Approx(counted_ert).epsilon(0.5));
    c.tf = scene::preset("soft");
  }
}
