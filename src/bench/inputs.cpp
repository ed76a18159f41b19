#include "bench/inputs.hpp"

#include <string>

#include "bench/benchmark.hpp"

namespace volperf::bench {

std::vector<float> random_counters(std::size_t n, std::uint64_t seed) {
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = float(mix64(seed + (i + 1) * 0x9e3779b97f4a7c15ULL) >> 44);  // 20 bits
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
