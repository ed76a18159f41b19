// Sort-last split rendering (render/split.hpp) with real PoCL kernels: the composite of the parts against
// the unsplit render in every mode, N = 1 bit for bit, the parts' samples adding up to the unsplit ray's,
// an empty part that takes no sample, and the compositing rules themselves.
#include <catch2/catch.hpp>

#include <algorithm>

#include "render/renderer.hpp"
#include "render/split.hpp"
#include "render/split_series.hpp"
#include "render_support.hpp"
#include "render_volumes.hpp"

using namespace volperf;
using scene::Mode;
using scene::Sampling;

namespace {

// The kernel's bound against the CPU reference (render_support.hpp): the split must stay within it of the
// unsplit image.
constexpr double kRmse = test::kRmseTrilinear;

struct SplitCase {
  Mode mode;
  int packet;  // 0: one ray per work-item; 16: SIMD packets (iso has only the first)
  bool shading = false;
};

const SplitCase kCases[] = {{Mode::Dvr, 16}, {Mode::Dvr, 0}, {Mode::Dvr, 16, true}, {Mode::Dvr, 0, true},
                       {Mode::Mip, 16}, {Mode::Mip, 0}, {Mode::Los, 16},       {Mode::Los, 0},
                       {Mode::Iso, 0}};

scene::RenderConfig split_case_config(const SplitCase& k) {
  auto c = test::small_config(k.mode, 40);
  c.rotate_x_deg = 23;
  c.rotate_y_deg = -37;  // oblique rays through every face and every split plane
  c.iso_value = 0.45;
  c.noise_threshold = 0.05;
  c.brick_size = 8;
  c.shading = k.shading;
  c.los_scale = 3;
  return c;
}

// Waves inside a ball, empty outside: bricks to skip, rays that terminate, surfaces across split planes.
volume::Volume test_volume() {
  const auto wavy = test::wavy_volume({34, 30, 26});
  return test::make_volume({34, 30, 26}, [&](double x, double y, double z) {
    const double r = std::hypot(x - 16.5, y - 14.5, z - 12.5);
    return r < 12.5 ? wavy.normalized(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)) : 0.0;
  });
}

std::uint64_t samples(const render::FrameResult& r) { return r.counters->samples; }

}  // namespace

TEST_CASE("split: one part renders the unsplit image bit for bit in every mode", "[render][split]") {
  const auto vol = test_volume();
  for (const SplitCase& k : kCases) {
    INFO(scene::to_string(k.mode) << " packet " << k.packet << " shading " << k.shading);
    render::Renderer whole(test::render_session(), vol);
    whole.packet = k.packet;
    const auto c = split_case_config(k);
    render::SplitRenderer split(test::render_session(), vol, 1, c, render::ghost_margin(c), &whole);
    const auto unsplit = whole.render(c, {.counters = true});
    const auto parts = split.render(c, {.counters = true});
    REQUIRE(parts.parts.size() == 1);
    CHECK(test::coverage(unsplit.image) > 0.1);
    CHECK(parts.image.rgba == unsplit.image.rgba);
    CHECK(parts.parts[0].image.rgba == unsplit.image.rgba);
    CHECK(samples(parts.parts[0]) == samples(unsplit));
  }
}

TEST_CASE("split: the composite of 2, 4 and 8 parts matches the unsplit image in every mode", "[render][split]") {
  const auto vol = test_volume();
  for (const SplitCase& k : kCases) {
    render::Renderer whole(test::render_session(), vol);
    whole.packet = k.packet;
    const auto c = split_case_config(k);
    const auto unsplit = whole.render(c);
    for (int n : {2, 4, 8}) {
      INFO(scene::to_string(k.mode) << " packet " << k.packet << " shading " << k.shading << ", " << n << " parts");
      render::SplitRenderer split(test::render_session(), vol, n, c, render::ghost_margin(c), &whole);
      const auto frame = split.render(c);
      REQUIRE(frame.parts.size() == std::size_t(n));
      const auto d = test::diff(frame.image, unsplit.image);
      INFO(d.describe());
      CHECK(d.rmse < kRmse);
      CHECK(d.max < 0.05);
      // Every part has something to show from this eye, and the view order is a permutation.
      auto order = frame.order;
      std::sort(order.begin(), order.end());
      for (int i = 0; i < n; ++i) CHECK(order[std::size_t(i)] == i);
    }
  }
}

TEST_CASE("split: without ERT and ESS the parts take exactly the unsplit ray's samples", "[render][split]") {
  // Each sample position belongs to one part (half-open at shared planes), so the parts' counts add up to
  // the unsplit count exactly. With ESS the parts' brick grids differ from the whole's (each is the part's
  // own, with bricks from its first voxel), and skipping takes other samples; with ERT a part beyond an
  // opaque one still samples; iso takes one sample before each part's first. Those are not compared here.
  const auto vol = test_volume();
  for (const SplitCase& k : {SplitCase{Mode::Dvr, 16}, SplitCase{Mode::Dvr, 0}, SplitCase{Mode::Mip, 16}, SplitCase{Mode::Los, 0}}) {
    render::Renderer whole(test::render_session(), vol);
    whole.packet = k.packet;
    auto c = split_case_config(k);
    c.ert = false;
    c.ess = false;
    if (k.packet == 16) {
      // Straight down z through the centre pixel of an odd image: that ray's samples sit exactly on integer
      // planes, so a shared plane's sample is counted twice (or never) unless the rule is half-open.
      c.rotate_x_deg = c.rotate_y_deg = 0;
      c.width = c.height = 41;
    }
    const auto unsplit = whole.render(c, {.counters = true});
    for (int n : {2, 4, 8}) {
      INFO(scene::to_string(k.mode) << " packet " << k.packet << ", " << n << " parts");
      render::SplitRenderer split(test::render_session(), vol, n, c, 0, &whole);
      const auto frame = split.render(c, {.counters = true});
      std::uint64_t sum = 0;
      for (const auto& p : frame.parts) sum += samples(p);
      CHECK(sum == samples(unsplit));
      CHECK(test::diff(frame.image, unsplit.image).rmse < kRmse);
    }
  }
}

TEST_CASE("split: an empty part takes no sample and costs about an empty render", "[render][split]") {
  // Content only below x = 12; the split plane of 2 parts is x = 16, so part 1 holds nothing visible.
  const auto vol = test::make_volume({32, 32, 32}, [](double x, double y, double z) {
    return x < 12 ? 0.3 + 0.4 * std::sin(0.3 * y) * std::cos(0.2 * z) : 0.0;
  });
  const auto nothing = test::make_volume({32, 32, 32}, [](double, double, double) { return 0.0; });
  auto c = split_case_config({Mode::Dvr, 16});
  c.rotate_x_deg = c.rotate_y_deg = 0;
  c.width = c.height = 64;
  render::Renderer empty(test::render_session(), nothing);
  render::SplitRenderer split(test::render_session(), vol, 2, c, 0, &empty);
  REQUIRE(split.parts()[1].region.lo[0] == 16);
  const auto counted = split.render(c, {.counters = true});
  CHECK(samples(counted.parts[0]) > 0);
  CHECK(samples(counted.parts[1]) == 0);
  CHECK(counted.parts[1].counters->working_set_bytes == std::optional<std::uint64_t>(0));
  // The fastest of a few frames each, alternating (the host is shared): within a small factor of the
  // whole empty volume's render, far from the cost of the part with content.
  double part_ms = 1e9, empty_ms = 1e9;
  for (int round = 0; round < 5; ++round) {
    part_ms = std::min(part_ms, split.render(c).parts[1].kernel_ms);
    empty_ms = std::min(empty_ms, empty.render(c).kernel_ms);
  }
  INFO("empty part " << part_ms << " ms, empty volume " << empty_ms << " ms");
  CHECK(part_ms > 0);
  CHECK(part_ms < 3 * empty_ms + 1.0);
}

// The collector's empty frame (collect/empty_frame.hpp): the whole volume through an empty clip region sets
// up every ray and writes every pixel, and no ray samples, in every mode and for both kernels.
TEST_CASE("split: the empty part view takes no sample and leaves every pixel without colour", "[render][split]") {
  const auto vol = test_volume();
  const render::PartView view = render::empty_part_view(vol.dims);
  for (const SplitCase& k : kCases) {
    render::Renderer r(test::render_session(), vol);
    r.packet = k.packet;
    const auto c = split_case_config(k);
    INFO(scene::to_string(k.mode) << " packet " << k.packet << " shading " << k.shading);
    REQUIRE(samples(r.render(c, {.counters = true})) > 0);  // the same view without the clip samples
    const auto empty = r.render(c, {.counters = true, .part = &view});
    REQUIRE(empty.counters);
    CHECK(samples(empty) == 0);
    CHECK(empty.counters->bricks_visited == 0);
    CHECK(empty.kernel_ms >= 0);
    // Nothing to composite: no colour (MIP and LOS write an opaque 0, DVR and iso a transparent one).
    bool black = true;
    for (std::size_t i = 0; i < empty.image.rgba.size(); i += 4)
      black = black && empty.image.rgba[i] == 0.0f && empty.image.rgba[i + 1] == 0.0f && empty.image.rgba[i + 2] == 0.0f;
    CHECK(black);
  }
}

TEST_CASE("split: compositing is over for DVR, max for MIP, a clamped sum for LOS, the front hit for iso", "[render][split]") {
  render::Image front(1, 1), back(1, 1);
  std::copy_n(std::array<float, 4>{0.2f, 0.1f, 0.0f, 0.5f}.data(), 4, front.rgba.data());
  std::copy_n(std::array<float, 4>{0.4f, 0.6f, 0.8f, 0.8f}.data(), 4, back.rgba.data());
  const auto dvr = render::composite({&front, &back}, Mode::Dvr);
  CHECK(dvr.rgba[0] == Approx(0.4f));
  CHECK(dvr.rgba[1] == Approx(0.4f));
  CHECK(dvr.rgba[3] == Approx(0.9f));
  const auto mip = render::composite({&front, &back}, Mode::Mip);
  CHECK(mip.rgba[0] == Approx(0.4f));
  CHECK(mip.rgba[3] == Approx(0.8f));
  const auto los = render::composite({&back, &back}, Mode::Los);
  CHECK(los.rgba[0] == Approx(0.8f));
  CHECK(los.rgba[2] == 1.0f);  // 1.6 clamped
  render::Image miss(1, 1);
  const auto iso = render::composite({&miss, &back, &front}, Mode::Iso);
  CHECK(iso.rgba[1] == Approx(0.6f));  // the first image with a hit, not the last
}

TEST_CASE("split series: per-part medians, the slowest part, imbalance and frame time", "[render][split]") {
  const auto vol = test_volume();
  const auto c = split_case_config({Mode::Dvr, 16});
  render::SplitRenderer split(test::render_session(), vol, 4, c, 0);
  const auto s = render::run_split_series(split, c, {.frames = 3, .warmup = 0});
  const auto sum = render::summarize(split, s);
  REQUIRE(sum.part.size() == 4);
  double slowest = 0, mean = 0;
  std::uint64_t held = 0;
  for (const auto& p : sum.part) {
    slowest = std::max(slowest, p.kernel_ms);
    mean += p.kernel_ms / 4;
    CHECK(p.bytes >= p.voxels);  // the part's own upload (uint8, pairs or plain layout)
    held += p.voxels;
  }
  CHECK(held > vol.voxel_count());  // shared planes are held twice
  CHECK(sum.slowest_ms == slowest);
  CHECK(sum.part[std::size_t(sum.slowest_part)].kernel_ms == slowest);
  CHECK(sum.mean_part_ms == Approx(mean));
  CHECK(sum.imbalance == Approx(slowest / mean));
  CHECK(sum.frame_ms == Approx(sum.slowest_ms + sum.composite_ms));
  CHECK(sum.composite_ms > 0);
  const auto j = render::to_json(sum);
  for (const char* key : {"parts", "composite_ms", "slowest_part", "slowest_ms", "mean_part_ms", "imbalance", "frame_ms"})
    CHECK(j.contains(key));
  for (const char* key : {"index", "lo", "hi", "voxels", "bytes", "kernel_ms", "rays", "samples", "bricks_visited",
                          "working_set_bytes"})
    CHECK(j["part"][0].contains(key));
}

TEST_CASE("split: down-sampling, 16-bit voxels, nearest sampling and the image path split alike", "[render][split]") {
  const auto vol8 = test_volume();
  const auto wavy16 = test::wavy_volume({34, 30, 26}, true);
  struct Variant {
    const char* what;
    const volume::Volume* vol;
    int packet;
    std::optional<render::VolumePath> path;
    int downsample;
    Sampling sampling;
  };
  const bool images = test::render_session().info().image_support;
  std::vector<Variant> variants = {{"down-sampled by 2", &vol8, 16, std::nullopt, 2, Sampling::Trilinear},
                                   {"16-bit, packet", &wavy16, 16, std::nullopt, 1, Sampling::Trilinear},
                                   {"16-bit, scalar", &wavy16, 0, std::nullopt, 1, Sampling::Trilinear},
                                   {"nearest, packet", &vol8, 16, std::nullopt, 1, Sampling::Nearest},
                                   {"nearest, scalar", &vol8, 0, std::nullopt, 1, Sampling::Nearest}};
  if (images) variants.push_back({"image path", &vol8, 0, render::VolumePath::Image, 1, Sampling::Trilinear});
  for (const auto& v : variants) {
    INFO(v.what);
    render::Renderer whole(test::render_session(), *v.vol);
    whole.packet = v.packet;
    whole.path = v.path;
    auto c = split_case_config({Mode::Dvr, v.packet, true});
    c.downsample = v.downsample;
    c.sampling = v.sampling;
    const auto unsplit = whole.render(c);
    render::SplitRenderer split(test::render_session(), *v.vol, 4, c, render::ghost_margin(c), &whole);
    CHECK(split.parts()[0].renderer->volume_path(c) == whole.volume_path(c));
    const auto frame = split.render(c);
    const auto d = test::diff(frame.image, unsplit.image);
    INFO(d.describe());
    CHECK(test::coverage(unsplit.image) > 0.05);  // the ball, half as many voxels across when down-sampled
    CHECK(d.rmse < kRmse);
    // A configuration needing more ghost voxels than the split holds, or another down-sampling, is refused.
    auto iso = c;
    iso.mode = Mode::Iso;
    CHECK_THROWS_AS(split.render(iso), std::invalid_argument);
    auto other = c;
    other.downsample = v.downsample == 1 ? 2 : 1;
    CHECK_THROWS_AS(split.render(other), std::invalid_argument);
  }
}

TEST_CASE("split: a part holds the one layout its configuration reads", "[render][split]") {
  const auto vol = test_volume();
  auto dvr = split_case_config({Mode::Dvr, 16});
  auto iso = split_case_config({Mode::Iso, 0});
  render::Renderer whole(test::render_session(), vol);
  whole.packet = 16;
  render::SplitRenderer split(test::render_session(), vol, 2, dvr, render::ghost_margin(iso), &whole);
  const auto& part = split.parts()[0];
  split.render(dvr);
  const std::uint64_t voxels = part.volume->voxel_count();
  CHECK(part.renderer->volume_path(dvr) == render::VolumePath::Pairs);  // uint8 on the packet kernel
  CHECK(part.renderer->memory().volume >= 2 * voxels);
  split.render(iso);  // the one-ray kernel reads the plain layout: the pairs are dropped
  CHECK(part.renderer->memory().volume >= voxels);
  CHECK(part.renderer->memory().volume < 2 * voxels);
}
