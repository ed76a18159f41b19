// The OpenCL ray caster (both kernel variants, real PoCL kernels) against the CPU reference renderer.
#include <catch2/catch.hpp>

#include "scene/downsample.hpp"
#include "render/reference.hpp"
#include "render/renderer.hpp"
#include "render_support.hpp"
#include "render_volumes.hpp"

using namespace volperf;
using scene::Mode;
using scene::Sampling;

namespace {

using test::kFractionNearest, test::kMaxTrilinear, test::kRmseNearest, test::kRmseTrilinear;

struct Case {
  Mode mode;
  Sampling sampling;
  int packet;  // 0 = one ray per work-item, 16 = SIMD packets
};

scene::RenderConfig case_config(const Case& k) {
  auto c = test::small_config(k.mode, 40);
  c.sampling = k.sampling;
  c.rotate_x_deg = 23;
  c.rotate_y_deg = -37;  // oblique rays through every face
  c.ert = false;         // the reference has no early termination
  c.iso_value = 0.45;
  c.noise_threshold = 0.05;
  c.brick_size = 8;
  return c;
}

}  // namespace

TEST_CASE("every mode matches the CPU reference on a small volume", "[render]") {
  const auto vol = test::wavy_volume({30, 26, 22});
  for (const Case k : {Case{Mode::Dvr, Sampling::Trilinear, 16}, Case{Mode::Dvr, Sampling::Trilinear, 0},
                       Case{Mode::Dvr, Sampling::Nearest, 16}, Case{Mode::Dvr, Sampling::Nearest, 0},
                       Case{Mode::Mip, Sampling::Trilinear, 16}, Case{Mode::Mip, Sampling::Nearest, 0},
                       Case{Mode::Los, Sampling::Trilinear, 16}, Case{Mode::Los, Sampling::Nearest, 0},
                       Case{Mode::Iso, Sampling::Trilinear, 0}, Case{Mode::Iso, Sampling::Nearest, 0}}) {
    render::Renderer renderer(test::render_session(), vol);
    renderer.packet = k.packet;
    auto c = case_config(k);
    INFO(scene::to_string(k.mode) << " " << scene::to_string(k.sampling) << " packet " << k.packet);
    const auto frame = renderer.render(c);
    const auto ref = render::render_reference(vol, c);
    const auto d = test::diff(frame.image, ref);
    INFO(d.describe());
    REQUIRE(frame.valid);
    CHECK(frame.kernel_ms > 0);
    CHECK(test::coverage(ref) > 0.1);  // the comparison is about something
    if (k.sampling == Sampling::Trilinear) {
      CHECK(d.rmse < kRmseTrilinear);
      CHECK(d.max < kMaxTrilinear);
    } else {
      CHECK(d.rmse < kRmseNearest);
      CHECK(d.fraction < kFractionNearest);
    }
  }
}

TEST_CASE("shading, 16-bit voxels, anisotropic spacing and down-sampling match the reference", "[render]") {
  const auto wavy16 = test::wavy_volume({28, 24, 20}, true);
  auto aniso = test::wavy_volume({24, 20, 16});
  aniso.spacing = {1.0, 1.5, 2.0};
  const auto wavy = test::wavy_volume({36, 32, 28});
  struct Variant {
    const volume::Volume* volume;
    bool shading;
    int downsample;
    const char* what;
  };
  for (const Variant& var : {Variant{&wavy, true, 1, "shaded DVR"}, Variant{&wavy16, false, 1, "uint16"},
                             Variant{&aniso, false, 1, "anisotropic spacing"}, Variant{&wavy, false, 2, "down-sampled x2"}}) {
    for (int packet : {16, 0}) {
      render::Renderer renderer(test::render_session(), *var.volume);
      renderer.packet = packet;
      auto c = case_config({Mode::Dvr, Sampling::Trilinear, packet});
      c.shading = var.shading;
      c.downsample = var.downsample;
      INFO(var.what << ", packet " << packet);
      const auto frame = renderer.render(c);
      const auto ref = render::render_reference(scene::downsample(*var.volume, var.downsample), c);
      const auto d = test::diff(frame.image, ref);
      INFO(d.describe());
      CHECK(test::coverage(ref) > 0.2);
      CHECK(d.rmse < kRmseTrilinear);
      CHECK(d.max < kMaxTrilinear);
    }
  }
}

TEST_CASE("random voxels (the worst case for interpolation) match the reference", "[render]") {
  const auto vol = test::random_volume({20, 20, 20}, 7);
  for (int packet : {16, 0}) {
    render::Renderer renderer(test::render_session(), vol);
    renderer.packet = packet;
    auto c = case_config({Mode::Dvr, Sampling::Trilinear, packet});
    const auto d = test::diff(renderer.render(c).image, render::render_reference(vol, c));
    INFO("packet " << packet << ": " << d.describe());
    CHECK(d.rmse < kRmseTrilinear);
    CHECK(d.max < kMaxTrilinear);
  }
}
