#pragma once
// Checks of kernel outputs against values the host computes from its own copy of the inputs.
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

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

// Exact comparison of every element with expected_at(i); alternative_at(i), asked only on a mismatch,
// may name a second right answer (a multiply-add fused or not). The message names the first wrong
// element and how many there are.
template <class ExpectedAt, class AlternativeAt = NoAlternative>
std::string check_elements(const float* got, std::size_t count, ExpectedAt expected_at,
                           AlternativeAt alternative_at = {}) {
  std::size_t wrong = 0, first = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (same_bits(got[i], expected_at(i))) continue;
    if (const std::optional<float> alternative = alternative_at(i); alternative && same_bits(got[i], *alternative))
      continue;
    if (wrong++ == 0) first = i;
  }
  return wrong ? mismatch_message(first, count, got[first], expected_at(first), wrong) : "";
}

// stream_read's per-work-item sums, repeated in the kernel's order (block layout, pairwise lanes);
// a relative tolerance leaves room for a device that adds in another order.
std::string check_read_sums(const RandomFloats& a, const float* sums, std::size_t items, std::size_t width,
                            std::size_t local, int fetch);

}  // namespace volperf::bench
