#include "bench/verify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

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

Mismatches parallel_check(std::size_t count, const std::function<Mismatches(std::size_t, std::size_t)>& check) {
  const std::size_t threads = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8);
  std::vector<Mismatches> parts(threads);
  std::vector<std::thread> workers;
  for (std::size_t t = 0; t < threads; ++t)
    workers.emplace_back([&, t] { parts[t] = check(count * t / threads, count * (t + 1) / threads); });
  for (auto& w : workers) w.join();
  Mismatches all;
  for (const auto& p : parts) {  // in range order, so `first` is the lowest wrong index
    if (p.wrong && all.wrong == 0) all.first = p.first;
    all.wrong += p.wrong;
  }
  return all;
}

namespace {

// The kernel's sum for one work-item (block layout, pairwise lane reduction) and the summed magnitudes.
std::pair<float, double> read_sum(const RandomFloats& a, std::size_t item, std::size_t width, std::size_t local,
                                  int fetch, std::vector<float>& lanes) {
  const std::size_t base = (item / local) * local * std::size_t(fetch) + item % local;  // in vectors
  double magnitude = 0;
  for (std::size_t j = 0; j < width; ++j) lanes[j] = 0;
  for (int k = 0; k < fetch; ++k)
    for (std::size_t j = 0; j < width; ++j) {
      const float x = a[(base + std::size_t(k) * local) * width + j];
      lanes[j] = k == 0 ? x : lanes[j] + x;
      magnitude += std::fabs(x);
    }
  for (std::size_t w = width / 2; w >= 1; w /= 2)
    for (std::size_t j = 0; j < w; ++j) lanes[j] += lanes[j + w];
  return {lanes[0], magnitude};
}

}  // namespace

std::string check_read_sums(const RandomFloats& a, const float* sums, std::size_t items, std::size_t width,
                            std::size_t local, int fetch) {
  const Mismatches m = parallel_check(items, [&](std::size_t begin, std::size_t end) {
    std::vector<float> lanes(width);
    Mismatches part;
    for (std::size_t item = begin; item < end; ++item) {
      const auto [expected, magnitude] = read_sum(a, item, width, local, fetch, lanes);
      // Written so that a NaN fails too.
      if (!(std::fabs(double(sums[item]) - double(expected)) <= 1e-5 * magnitude) && part.wrong++ == 0)
        part.first = item;
    }
    return part;
  });
  if (!m.wrong) return "";
  std::vector<float> lanes(width);
  return mismatch_message(m.first, items, sums[m.first], read_sum(a, m.first, width, local, fetch, lanes).first,
                          m.wrong);
}

}  // namespace volperf::bench
