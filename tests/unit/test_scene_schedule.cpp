// How a device hands out work-groups, and the busiest compute unit's share that decides a frame's time:
// PoCL's runs, greedy hand-out, the resampling of a coarse grid onto work-groups, and the frame feature
// built on them, against the real kernel's per-pixel counts.
#include <catch2/catch.hpp>

#include <numeric>

#include "frame/measure.hpp"
#include "render/renderer.hpp"
#include "render_support.hpp"
#include "scene/schedule.hpp"
#include "volume/generate.hpp"

using namespace volperf;
using scene::GroupDispatch;
using scene::GroupSchedule;

TEST_CASE("schedule: PoCL's CPU driver hands out runs of work-groups, shrinking towards the end", "[scene]") {
  const GroupSchedule two{32, 32, 2, GroupDispatch::PoclChunks};
  // 512 x 512 pixels in 32 x 32-pixel groups: 256 groups, a quarter of the image per run at first.
  CHECK(scene::dispatch_runs(256, two) == std::vector<std::size_t>{64, 64, 64, 32, 16, 8, 4, 2, 1, 1});
  // Above 256 x units^2 groups the runs are up to 256 x units long.
  const auto big = scene::dispatch_runs(5000, two);
  CHECK(big.front() == 512);
  CHECK(std::accumulate(big.begin(), big.end(), std::size_t(0)) == 5000);
  CHECK(scene::dispatch_runs(3, two) == std::vector<std::size_t>{2, 1});
  CHECK(scene::dispatch_runs(0, two).empty());
  const GroupSchedule gpu{8, 8, 40, GroupDispatch::Single};
  CHECK(scene::dispatch_runs(5, gpu) == std::vector<std::size_t>(5, 1));
  CHECK(scene::parse_group_dispatch(scene::to_string(GroupDispatch::PoclChunks)) == GroupDispatch::PoclChunks);
  CHECK(scene::parse_group_dispatch("single") == GroupDispatch::Single);
  CHECK_THROWS_AS(scene::parse_group_dispatch("dynamic"), std::invalid_argument);
}

TEST_CASE("schedule: the busiest unit's cost times the units, from balanced to all on one unit", "[scene]") {
  const GroupSchedule two{32, 32, 2, GroupDispatch::PoclChunks};
  std::vector<double> even(256, 1.0);
  CHECK(scene::busiest_unit_cost(even, two) == Approx(256));  // the units finish together
  // All the work in the third run (groups 128-191): one unit takes it while the other finishes the rest.
  std::vector<double> third(256, 0.0);
  for (int g = 128; g < 192; ++g) third[std::size_t(g)] = 1;
  CHECK(scene::busiest_unit_cost(third, two) == Approx(2 * 64));
  // Split over the first two runs, which the two units start with: balanced.
  std::vector<double> halves(256, 0.0);
  halves[10] = halves[100] = 5;
  CHECK(scene::busiest_unit_cost(halves, two) == Approx(10));
  // One group at a time: a single heavy group still holds one unit.
  const GroupSchedule four{8, 8, 4, GroupDispatch::Single};
  std::vector<double> one_heavy(64, 1.0);
  one_heavy[0] = 63;
  CHECK(scene::busiest_unit_cost(one_heavy, four) == Approx(4 * 63));
  CHECK(scene::busiest_unit_cost(even, four) == Approx(256));
  CHECK(scene::busiest_unit_cost({}, four) == 0);
  // One unit: the total, whatever the dispatch.
  CHECK(scene::busiest_unit_cost(third, {32, 32, 1, GroupDispatch::PoclChunks}) == Approx(64));
}

TEST_CASE("schedule: a coarse grid's values go to the work-groups by area, totals kept", "[scene]") {
  const GroupSchedule s{32, 32, 2, GroupDispatch::PoclChunks};
  // 16 x 16 cells over 512 x 512: one cell per group, in the same order.
  std::vector<double> cells(256);
  std::iota(cells.begin(), cells.end(), 1.0);
  CHECK(scene::group_costs(cells, 16, 16, 512, 512, s) == cells);
  // 8 x 8 cells over 512 x 512: each cell spreads evenly over 2 x 2 groups.
  std::vector<double> coarse(64, 0.0);
  coarse[9] = 4;  // cell (1, 1): pixels 64-127 in x and y, groups (2..3, 2..3)
  const auto g = scene::group_costs(coarse, 8, 8, 512, 512, s);
  REQUIRE(g.size() == 256);
  for (int gy = 0; gy < 16; ++gy)
    for (int gx = 0; gx < 16; ++gx)
      CHECK(g[std::size_t(gy * 16 + gx)] == Approx(gx / 2 == 1 && gy / 2 == 1 ? 1.0 : 0.0));
  // An image that is not a whole number of groups (500 x 300: 16 x 10 groups, the last ones partial), and
  // cells that straddle groups: every value lands somewhere, in proportion to the area.
  std::vector<double> odd(7 * 5);
  std::iota(odd.begin(), odd.end(), 0.5);
  const auto h = scene::group_costs(odd, 7, 5, 500, 300, s);
  REQUIRE(h.size() == 16 * 10);
  CHECK(std::accumulate(h.begin(), h.end(), 0.0) == Approx(std::accumulate(odd.begin(), odd.end(), 0.0)));
  // Per-pixel cells are summed per group.
  std::vector<double> pixels(64 * 48, 1.0);
  const auto p = scene::group_costs(pixels, 64, 48, 64, 48, s);
  CHECK(p == std::vector<double>{32 * 32, 32 * 32, 32 * 16, 32 * 16});
}

TEST_CASE("schedule: est_samples_busiest follows the kernel's own per-pixel counts under the device's schedule", "[scene][frame]") {
  auto& session = test::render_session();
  const auto vol = volume::generate("phantom", {64, 64, 64}, 2);
  render::Renderer renderer(session, vol);
  scene::RenderConfig c = test::small_config(scene::Mode::Dvr, 256);
  c.tf = scene::preset("soft");
  c.distance = 3;
  // Two units with PoCL's runs, whatever this host has: 256 x 256 pixels in 32 x 32 groups are 64 groups,
  // handed out in runs of 32, 16, 8, ..., so how the image's work falls into the runs decides the time.
  GroupSchedule s = renderer.group_schedule(c);
  s.units = 2;
  s.dispatch = GroupDispatch::PoclChunks;
  frame::FeatureProbe probe(renderer.rendered_volume(1), renderer.brick_grid(1, 16), 32, s);
  frame::FeatureProbe one_unit(renderer.rendered_volume(1), renderer.brick_grid(1, 16), 32);
  int unbalanced = 0;
  for (double ry : {0.0, 70.0, 160.0, 250.0}) {
    c.rotate_y_deg = ry;
    c.rotate_x_deg = 20 + ry / 4;
    const auto f = frame::probe_frame(renderer, probe, c).features;
    const auto frame = renderer.render(c, {.counters = true});
    const std::vector<double> pixels(frame.samples_per_pixel.begin(), frame.samples_per_pixel.end());
    const double counted = scene::busiest_unit_cost(scene::group_costs(pixels, c.width, c.height, c.width, c.height, s), s) / 1e6;
    const double total = double(frame.counters->samples) / 1e6;
    INFO("rotation " << ry << ": busiest estimated " << f[frame::EstSamplesBusiest] << " M, counted " << counted
                     << " M, total counted " << total << " M");
    CHECK(counted >= total * (1 - 1e-12));
    CHECK(counted <= 2 * total * (1 + 1e-12));
    CHECK(f[frame::EstSamplesBusiest] >= f[frame::EstSamplesErt] * (1 - 1e-12));
    CHECK(f[frame::EstSamplesBusiest] == Approx(counted).epsilon(0.1));
    unbalanced += counted > 1.05 * total;
    // With one unit (the default) the feature is the samples estimate itself.
    const auto g = frame::probe_frame(renderer, one_unit, c).features;
    CHECK(g[frame::EstSamplesBusiest] == Approx(g[frame::EstSamplesErt]));
  }
  CHECK(unbalanced > 0);  // the test would not tell a schedule from the total otherwise
}
