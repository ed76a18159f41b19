#pragma once
// Benchmark input data, addressable by index: the host recomputes any input element for verification
// instead of keeping a copy of arrays hundreds of MiB long.
#include <cstdint>
#include <cstring>
#include <vector>

namespace volperf::bench {

// SplitMix64's output function on a counter: a fast, well-mixed hash of (seed, index).
inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Random sign, exponent 2^-16..2^15 and all 23 mantissa bits random: 29 of 32 bits carry entropy, so
// memory-compression hardware cannot shrink the traffic, and there are no zeros, denormals,
// infinities or NaNs to slow or confuse the arithmetic.
class RandomFloats {
 public:
  explicit RandomFloats(std::uint64_t seed) : seed_(seed) {}
  float operator[](std::size_t i) const {
    const std::uint64_t r = mix64(seed_ + (std::uint64_t(i / 2) + 1) * 0x9e3779b97f4a7c15ULL);
    const std::uint32_t bits = std::uint32_t(r >> (32 * (i % 2)));
    const std::uint32_t exponent = 127u - 16u + ((bits >> 23) & 31u);
    const std::uint32_t word = (bits & 0x80000000u) | (exponent << 23) | (bits & 0x007fffffu);
    float f;
    std::memcpy(&f, &word, sizeof f);
    return f;
  }

 private:
  std::uint64_t seed_;
};

// Integer-valued floats in [0, 2^20), exact under repeated +1.
std::vector<float> random_counters(std::size_t n, std::uint64_t seed);

}  // namespace volperf::bench
