#include "collect/interleave.hpp"

#include <algorithm>

namespace volperf::collect {

std::vector<std::vector<std::size_t>> interleave_groups(const std::vector<std::uint64_t>& bytes, std::uint64_t limit) {
  std::vector<std::vector<std::size_t>> groups;
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (groups.empty() || sum + bytes[i] > limit) {
      groups.emplace_back();
      sum = 0;
    }
    groups.back().push_back(i);
    sum += bytes[i];
  }
  return groups;
}

std::uint64_t interleave_limit_bytes(std::uint64_t global_mem_bytes) {
  return std::min<std::uint64_t>(global_mem_bytes / 4, std::uint64_t(1) << 30);
}

}  // namespace volperf::collect
