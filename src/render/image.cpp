#include "render/image.hpp"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "core/error.hpp"
#include "core/output.hpp"

namespace volperf::render {
namespace {

double clamp01(float v) { return std::clamp(double(v), 0.0, 1.0); }

void check_same_size(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("images differ in size");
}

std::vector<unsigned char> to_rgb8(const Image& image) {
  std::vector<unsigned char> rgb(std::size_t(image.width) * image.height * 3);
  for (std::size_t i = 0; i < std::size_t(image.width) * image.height; ++i)
    for (int c = 0; c < 3; ++c) rgb[3 * i + c] = (unsigned char)std::lround(clamp01(image.rgba[4 * i + c]) * 255.0);
  return rgb;
}

void write_png(const std::string& path, int w, int h, const std::vector<unsigned char>& rgb) {
  // Closed through output::close_file so that a failed last write (a full disk) is an error too.
  std::unique_ptr<FILE, int (*)(FILE*)> file(output::open_file(path), std::fclose);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw Error(ErrorKind::Runtime, at(path, "libpng could not be initialised"));
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    const int error = errno;  // libpng's own writer reports a failed fwrite by png_error
    throw Error(ErrorKind::Runtime, at(path, std::string("writing the PNG failed") + (error ? ": " + std::string(std::strerror(error)) : "")));
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < h; ++y) png_write_row(png, rgb.data() + std::size_t(y) * w * 3);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  output::close_file(file.release(), path);
}

}  // namespace

std::string Image::invalid_reason() const {
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 4; ++c) {
        const float v = pixel(x, y)[c];
        if (std::isnan(v)) return "NaN at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")";
        if (std::isinf(v)) return "infinity at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")";
      }
  return "";
}

double rmse_rgb(const Image& a, const Image& b) {
  check_same_size(a, b);
  double sum = 0;
  const std::size_t n = std::size_t(a.width) * a.height;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const double d = clamp01(a.rgba[4 * i + c]) - clamp01(b.rgba[4 * i + c]);
      sum += d * d;
    }
  return n ? std::sqrt(sum / (3.0 * n)) : 0.0;
}

double max_abs_rgb(const Image& a, const Image& b) {
  check_same_size(a, b);
  double m = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i)
    if (i % 4 != 3) m = std::max(m, std::fabs(clamp01(a.rgba[i]) - clamp01(b.rgba[i])));
  return m;
}

double fraction_differing(const Image& a, const Image& b, double tolerance) {
  check_same_size(a, b);
  const std::size_t n = std::size_t(a.width) * a.height;
  std::size_t differing = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double m = 0;
    for (int c = 0; c < 3; ++c) m = std::max(m, std::fabs(clamp01(a.rgba[4 * i + c]) - clamp01(b.rgba[4 * i + c])));
    differing += m > tolerance;
  }
  return n ? double(differing) / n : 0.0;
}

void write_image(const Image& image, const std::string& path) {
  const auto dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  const auto rgb = to_rgb8(image);
  if (ext == ".png" || ext == ".PNG") return write_png(path, image.width, image.height, rgb);
  if (ext != ".ppm" && ext != ".PPM") fail_usage(path + ": image file must end in .png or .ppm");
  const std::string header = "P6\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  std::string bytes = header + std::string(rgb.begin(), rgb.end());
  output::write_file(path, bytes);
}

}  // namespace volperf::render
