// Every kernel variant x volume path (src/render/layout.hpp) renders what the CPU reference renders, in
// every mode, and the start-up probe's choice is one of them and is what the renderer then uses.
#include <catch2/catch.hpp>

#include "render/probe.hpp"
#include "render/reference.hpp"
#include "render/renderer.hpp"
#include "render_support.hpp"
#include "render_volumes.hpp"

using namespace volperf;
using render::VolumePath;
using scene::Mode;
using scene::Sampling;

namespace {

using test::kFractionNearest, test::kMaxTrilinear, test::kRmseNearest, test::kRmseTrilinear;

struct Path {
  int packet;
  VolumePath path;
};

scene::RenderConfig oblique(Mode mode, Sampling sampling) {
  auto c = test::small_config(mode, 40);
  c.sampling = sampling;
  c.rotate_x_deg = 23;
  c.rotate_y_deg = -37;
  c.ert = false;  // the reference has no early termination
  c.iso_value = 0.45;
  c.noise_threshold = 0.05;
  c.brick_size = 8;
  return c;
}

void check_paths(const volume::Volume& vol, const std::vector<Path>& paths) {
  const bool images = test::render_session().info().image_support;
  for (const Path p : paths) {
    if (p.path == VolumePath::Image && !images) continue;  // the probe offers no image path there either
    int variant = 0;
    for (Mode mode : {Mode::Dvr, Mode::Mip, Mode::Los, Mode::Iso})
      for (Sampling sampling : {Sampling::Trilinear, Sampling::Nearest}) {
        // Skipping on for every other case: both ways for each mode, half the kernel builds of all four.
        const bool ess = (variant++ + int(mode)) % 2 == 1;
        {
          render::Renderer renderer(test::render_session(), vol);
          renderer.packet = p.packet;
          renderer.path = p.path;
          auto c = oblique(mode, sampling);
          c.ess = ess;
          INFO(scene::to_string(mode) << " " << scene::to_string(sampling) << " packet " << p.packet << " path "
                                      << render::to_string(p.path) << " ess " << ess);
          // Iso always runs the scalar kernel, which has no pairs layout: it falls back to plain.
          const bool scalar = mode == Mode::Iso || p.packet == 0;
          CHECK(renderer.volume_path(c) == (scalar && p.path == VolumePath::Pairs ? VolumePath::Plain : p.path));
          CHECK(renderer.packet_width(c) == (scalar ? 0 : p.packet));
          const auto frame = renderer.render(c);
          const auto ref = render::render_reference(vol, c);
          const auto d = test::diff(frame.image, ref);
          INFO(d.describe());
          REQUIRE(frame.valid);
          CHECK(test::coverage(ref) > 0.1);
          if (sampling == Sampling::Trilinear) {
            CHECK(d.rmse < kRmseTrilinear);
            CHECK(d.max < kMaxTrilinear);
          } else {
            CHECK(d.rmse < kRmseNearest);
            CHECK(d.fraction < kFractionNearest);
          }
        }
      }
  }
}

}  // namespace

TEST_CASE("every kernel variant and volume path matches the CPU reference in every mode", "[render][paths]") {
  check_paths(test::wavy_volume({30, 26, 22}),
              {{16, VolumePath::Pairs}, {16, VolumePath::Plain}, {0, VolumePath::Plain}, {0, VolumePath::Image}});
}

TEST_CASE("16-bit volumes: plain and image paths match the reference, pairs falls back to plain", "[render][paths]") {
  const auto vol = test::wavy_volume({28, 24, 20}, true);
  check_paths(vol, {{16, VolumePath::Plain}, {0, VolumePath::Plain}, {0, VolumePath::Image}});
  render::Renderer renderer(test::render_session(), vol);
  renderer.packet = 16;
  renderer.path = VolumePath::Pairs;
  CHECK(renderer.volume_path(test::small_config(Mode::Dvr)) == VolumePath::Plain);
}

TEST_CASE("random voxels through the pairs layout and the image path match the reference", "[render][paths]") {
  const auto vol = test::random_volume({20, 20, 20}, 7);
  for (const Path p : {Path{16, VolumePath::Pairs}, Path{16, VolumePath::Plain}, Path{0, VolumePath::Image}}) {
    if (p.path == VolumePath::Image && !test::render_session().info().image_support) continue;
    render::Renderer renderer(test::render_session(), vol);
    renderer.packet = p.packet;
    renderer.path = p.path;
    auto c = oblique(Mode::Dvr, Sampling::Trilinear);
    c.shading = true;  // gradients read the layout too
    const auto d = test::diff(renderer.render(c).image, render::render_reference(vol, c));
    INFO(render::to_string(p.path) << ": " << d.describe());
    CHECK(d.rmse < kRmseTrilinear);
    CHECK(d.max < kMaxTrilinear);
  }
}

TEST_CASE("the probe times every candidate, keeps the fastest (or the default within 10 %) and holds only its layout", "[render][paths]") {
  const auto vol = test::wavy_volume({32, 32, 32});
  render::Renderer renderer(test::render_session(), vol);
  const auto c = test::small_config(Mode::Dvr, 32);
  const auto choice = render::probe_paths(renderer, c, 32, 2);
  const auto& info = test::render_session().info();
  CHECK(choice.how == "probe");
  REQUIRE(choice.candidates.size() == render::path_candidates(info, vol.storage).size());
  double best = 1e300;
  for (const auto& cand : choice.candidates) {
    INFO(render::to_string(cand.path) << " packet " << cand.packet << " " << cand.error);
    CHECK(cand.error.empty());
    CHECK(cand.min_ms > 0);
    best = std::min(best, cand.min_ms);
  }
  const auto chosen = std::find_if(choice.candidates.begin(), choice.candidates.end(), [&](const auto& x) {
    return x.packet == choice.packet && x.path == choice.path;
  });
  REQUIRE(chosen != choice.candidates.end());
  render::Renderer plain_renderer(test::render_session(), vol);
  const auto deflt = render::current_path(plain_renderer, c);  // no packet or path set: the device's default
  CHECK(deflt.how == "default");
  if (choice.packet == deflt.packet && choice.path == deflt.path) CHECK(chosen->min_ms <= best / 0.9);
  else CHECK(chosen->min_ms == best);
  CHECK(renderer.packet_width(c) == choice.packet);
  CHECK(renderer.volume_path(c) == choice.path);
  CHECK(renderer.memory().volume == std::uint64_t(render::bytes_per_voxel(choice.path, vol.storage)) * vol.voxel_count() +
                                        (choice.path == VolumePath::Image ? 0 : 8));
  const auto j = choice.to_json();
  CHECK(j["volume_path"] == render::to_string(choice.path));
  CHECK(j["probe"].size() == choice.candidates.size());
}

TEST_CASE("the packed table's transparent floor is where its first opaque entry starts", "[render][paths]") {
  const auto ramp = scene::preset("ramp").kernel_table(4096, 1.0);
  const auto t = render::kernel_tf_table(ramp, true);
  REQUIRE(t.packed.size() == 4096);
  CHECK(t.bytes() == 4096u * 8u);
  // ramp: alpha is 0 up to 0.25 (point values of src/scene/transfer_function.cpp), then rises.
  CHECK(t.floor == Approx(0.25).margin(1.0 / 4095));
  for (int i = 0; i < 4096; ++i) {
    const double s = i / 4095.0;
    const bool opaque = (t.packed[i] >> 48) != 0;
    if (s < t.floor) CHECK_FALSE(opaque);
    if (s > t.floor + 1.0 / 4095) CHECK(opaque);
  }
  CHECK(render::kernel_tf_table(ramp, false).floor == -1.0f);  // the float table is always read
  CHECK(render::kernel_tf_table(scene::preset("opaque").kernel_table(4096, 1.0), true).floor == Approx(0.5).margin(1.0 / 4095));
  const scene::TransferFunction everywhere("everywhere", {{0, 1, 1, 1, 0.5}, {1, 1, 1, 1, 0.5}});
  CHECK(render::kernel_tf_table(everywhere.kernel_table(4096, 1.0), true).floor == -1.0f);  // no entry is transparent
  const scene::TransferFunction nowhere("nowhere", {{0, 1, 1, 1, 0}, {1, 1, 1, 1, 0}});
  CHECK(render::kernel_tf_table(nowhere.kernel_table(4096, 1.0), true).floor > 1.0f);  // every entry is
}
