#include "bench/verify.hpp"

#include <cstdio>

namespace volperf::bench {

MappedFloats::MappedFloats(cl::CommandQueue& queue, const cl::Buffer& buffer, std::size_t count)
    : queue_(queue), buffer_(buffer) {
  data_ = static_cast<const float*>(queue.enqueueMapBuffer(buffer_, CL_TRUE, CL_MAP_READ, 0, count * sizeof(float)));
}

MappedFloats::~MappedFloats() {
  try {
    queue_.enqueueUnmapMemObject(buffer_, const_cast<float*>(data_));
    queue_.finish();
  } catch (const cl::Error&) {
    // Nothing useful to do in a destructor; the next command on the queue reports the failure.
  }
}

std::string mismatch_message(std::size_t index, std::size_t count, float got, float expected, std::size_t wrong) {
  char text[200];
  std::snprintf(text, sizeof text, "wrong result: element %zu of %zu is %.9g, expected %.9g (%zu elements wrong)", index,
                count, double(got), double(expected), wrong);
  return text;
}

std::string check_read_sums(const RandomFloats& a, const float* sums, std::size_t items, std::size_t width,
                            std::size_t local, int fetch) {
  std::vector<float> lanes(width);
  std::size_t wrong = 0, first = 0;
  float first_expected = 0;
  for (std::size_t item = 0; item < items; ++item) {
    const std::size_t base = (item / local) * local * std::size_t(fetch) + item % local;  // in vectors
    double magnitude = 0;
    for (std::size_t j = 0; j < width; ++j) lanes[j] = a[base * width + j];
    for (int k = 1; k < fetch; ++k)
      for (std::size_t j = 0; j < width; ++j) lanes[j] += a[(base + std::size_t(k) * local) * width + j];
    for (int k = 0; k < fetch; ++k)
      for (std::size_t j = 0; j < width; ++j) magnitude += std::fabs(a[(base + std::size_t(k) * local) * width + j]);
    for (std::size_t w = width / 2; w >= 1; w /= 2)
      for (std::size_t j = 0; j < w; ++j) lanes[j] += lanes[j + w];
    // Written so that a NaN fails too.
    if (!(std::fabs(double(sums[item]) - double(lanes[0])) <= 1e-5 * magnitude) && wrong++ == 0) {
      first = item;
      first_expected = lanes[0];
    }
  }
  return wrong ? mismatch_message(first, items, sums[first], first_expected, wrong) : "";
}

}  // namespace volperf::bench
