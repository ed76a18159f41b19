#pragma once
// Shared by the renderer tests: one OpenCL session per test process and image comparison.
#include <cstdio>
#include <string>

#include "device/discovery.hpp"
#include "device/session.hpp"
#include "scene/config.hpp"
#include "render/image.hpp"

namespace volperf::test {

// Kernel-vs-reference tolerances (RGB in 0..1; see docs/ray-caster.md, "Renderer tests"), one set for every
// renderer test. The kernel works in float, reads the transfer function at the nearest of 4096 entries and
// places samples with float ray parameters; the reference is double precision and exact. Observed on PoCL:
// rmse <= 3e-5, max <= 3e-4; the bounds leave room for other devices' float rounding. Nearest sampling can
// pick the other voxel where a sample sits within rounding of a voxel boundary, so it is judged by the share
// of pixels off.
inline constexpr double kRmseTrilinear = 1e-3, kMaxTrilinear = 0.01;
inline constexpr double kRmseNearest = 0.01, kFractionNearest = 0.01;

inline device::Session& render_session() {
  static device::Session session(device::select(device::discover(), "").front());
  return session;
}

// A small configuration: the defaults (comparison settings) at a test-sized image.
inline scene::RenderConfig small_config(scene::Mode mode, int size = 48) {
  scene::RenderConfig c;
  c.mode = mode;
  c.width = c.height = size;
  return c;
}

struct ImageDiff {
  double rmse = 0, max = 0, fraction = 0;  // fraction of pixels off by more than 0.05
  std::string describe() const {
    char buf[128];
    std::snprintf(buf, sizeof buf, "rmse %.5f, max %.4f, %.2f%% of pixels > 0.05", rmse, max, 100 * fraction);
    return buf;
  }
};

inline ImageDiff diff(const render::Image& a, const render::Image& b) {
  return {render::rmse_rgb(a, b), render::max_abs_rgb(a, b), render::fraction_differing(a, b, 0.05)};
}

// Fraction of pixels whose alpha exceeds 0.5 (the image "coverage").
inline double coverage(const render::Image& image) {
  std::size_t n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) n += image.pixel(x, y)[3] > 0.5f;
  return double(n) / (double(image.width) * image.height);
}

}  // namespace volperf::test
