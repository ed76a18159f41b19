// Input data and the vector types the kernels are built for.
#include <cstring>

#include "bench/benchmark.hpp"

namespace volperf::bench {
namespace {

// SplitMix64: fast, full-period, and good enough that its output does not compress.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
};

}  // namespace

std::vector<float> random_floats(std::size_t n, std::uint64_t seed) {
  std::vector<float> out(n);
  SplitMix64 rng{seed};
  for (std::size_t i = 0; i < n; i += 2) {
    const std::uint64_t r = rng.next();
    for (std::size_t half = 0; half < 2 && i + half < n; ++half) {
      const std::uint32_t bits = std::uint32_t(r >> (32 * half));
      const std::uint32_t sign = bits & 0x80000000u;
      const std::uint32_t exponent = 127u - 16u + ((bits >> 23) & 31u);  // 2^-16 .. 2^15
      const std::uint32_t word = sign | (exponent << 23) | (bits & 0x007fffffu);
      std::memcpy(&out[i + half], &word, sizeof word);
    }
  }
  return out;
}

std::vector<float> random_counters(std::size_t n, std::uint64_t seed) {
  std::vector<float> out(n);
  SplitMix64 rng{seed};
  for (auto& x : out) x = float(rng.next() >> 44);  // 20 bits
  return out;
}

std::string vector_type(int width) {
  switch (width) {
    case 1: return "float";
    case 2: case 4: case 8: case 16: return "float" + std::to_string(width);
    case 3: throw Unsupported("float3 is padded to 16 bytes in buffers, so it is not measured");
    default: throw Unsupported("OpenCL C has no float vector of width " + std::to_string(width));
  }
}

}  // namespace volperf::bench
