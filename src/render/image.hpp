#pragma once
// A rendered frame: RGBA floats, row 0 at the top, colour premultiplied over a black background.
#include <string>
#include <vector>

namespace volperf::render {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;  // width * height * 4

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(std::size_t(w) * h * 4, 0.0f) {}
  float* pixel(int x, int y) { return rgba.data() + (std::size_t(y) * width + x) * 4; }
  const float* pixel(int x, int y) const { return rgba.data() + (std::size_t(y) * width + x) * 4; }
  // First problem that makes the frame unusable ("NaN at pixel (x, y)"), empty when it is valid.
  std::string invalid_reason() const;
};

// Root-mean-square difference of the RGB channels (each clamped to 0..1) over all pixels.
double rmse_rgb(const Image& a, const Image& b);
// Largest absolute RGB difference (clamped to 0..1).
double max_abs_rgb(const Image& a, const Image& b);
// Fraction of pixels whose largest RGB difference exceeds `tolerance`.
double fraction_differing(const Image& a, const Image& b, double tolerance);

// 8-bit sRGB-free conversion (values clamped to 0..1 and rounded). Format from the extension: .png
// (RGB, libpng) or .ppm (binary P6). Throws Error(Runtime) naming the file when it cannot be written and
// Error(Usage) for another extension.
void write_image(const Image& image, const std::string& path);

}  // namespace volperf::render
