#pragma once
// Checks of kernel outputs against values the host recomputes from the inputs' generator.
#include <cstring>
#include <functional>
#include <optional>
#include <string>

#include "bench/inputs.hpp"
#include "device/opencl.hpp"

namespace volperf::bench {

// A buffer mapped for reading for the life of the object (zero-copy on host-memory devices).
class MappedFloats {
 public:
  MappedFloats(cl::CommandQueue& queue, const cl::Buffer& buffer, std::size_t count);
  ~MappedFloats();
  MappedFloats(const MappedFloats&) = delete;
  MappedFloats& operator=(const MappedFloats&) = delete;
  const float* data() const { return data_; }

 private:
  cl::CommandQueue& queue_;
  cl::Buffer buffer_;
  const float* data_;
};

inline bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// For operations with a single right answer.
struct NoAlternative {
  std::optional<float> operator()(std::size_t) const { return std::nullopt; }
};

std::string mismatch_message(std::size_t index, std::size_t count, float got, float expected, std::size_t wrong);

// Wrong elements of one range [begin, end): how many, and the first.
struct Mismatches {
  std::size_t wrong = 0, first = 0;
};
// Runs check over `count` elements split across the host's threads (verifying hundreds of MiB is
// otherwise a large part of a run) and merges the ranges' findings.
Mismatches parallel_check(std::size_t count, const std::function<Mismatches(std::size_t, std::size_t)>& check);

// Exact comparison of every element with expected_at(i); alternative_at(i), asked only on a mismatch,
// may name a second right answer (a multiply-add fused or not). The message names the first wrong
// element and how many there are.
template <class ExpectedAt, class AlternativeAt = NoAlternative>
std::string check_elements(const float* got, std::size_t count, ExpectedAt expected_at,
                           AlternativeAt alternative_at = {}) {
  const Mismatches m = parallel_check(count, [&](std::size_t begin, std::size_t end) {
    Mismatches part;
    for (std::size_t i = begin; i < end; ++i) {
      if (same_bits(got[i], expected_at(i))) continue;
      if (const std::optional<float> alt = alternative_at(i); alt && same_bits(got[i], *alt)) continue;
      if (part.wrong++ == 0) part.first = i;
    }
    return part;
  });
  return m.wrong ? mismatch_message(m.first, count, got[m.first], expected_at(m.first), m.wrong) : "";
}

// stream_read's per-work-item sums, repeated in the kernel's order (block layout, pairwise lanes);
// a relative tolerance leaves room for a device that adds in another order.
std::string check_read_sums(const RandomFloats& a, const float* sums, std::size_t items, std::size_t width,
                            std::size_t local, int fetch);

}  // namespace volperf::bench
