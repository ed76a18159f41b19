#include "scene/split.hpp"

#include <stdexcept>
#include <string>

namespace volperf::scene {

std::array<std::uint32_t, 3> SplitPart::voxel_dims() const {
  return {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
}

std::uint64_t SplitPart::voxels() const {
  const auto d = voxel_dims();
  return std::uint64_t(d[0]) * d[1] * d[2];
}

namespace {

// The plane that halves [lo, hi], moved to a multiple of `align` when one lies in the middle half of the
// extent (bricks then line up with the whole volume's); otherwise the exact middle.
std::uint32_t split_plane(std::uint32_t lo, std::uint32_t hi, std::uint32_t align) {
  const std::uint32_t mid = lo + (hi - lo) / 2;
  if (align > 1) {
    const std::uint32_t quarter = (hi - lo) / 4;
    const std::uint32_t down = mid / align * align, up = down + align;
    const std::uint32_t best = (mid - down <= up - mid) ? down : up;
    if (best > lo && best < hi && best + quarter >= mid && best <= mid + quarter) return best;
  }
  return mid;
}

int build(Split& split, const SplitPart& region, int parts, std::uint32_t align) {
  const int index = int(split.nodes.size());
  split.nodes.emplace_back();
  if (parts == 1) {
    split.nodes[index].part = int(split.parts.size());
    split.parts.push_back(region);
    return index;
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (region.hi[a] - region.lo[a] > region.hi[axis] - region.lo[axis]) axis = a;
  if (region.hi[axis] - region.lo[axis] < 2)
    throw std::invalid_argument("a volume of " + std::to_string(split.volume_dims[0]) + "x" +
                                std::to_string(split.volume_dims[1]) + "x" + std::to_string(split.volume_dims[2]) +
                                " voxels cannot be split into that many parts");
  const std::uint32_t plane = split_plane(region.lo[axis], region.hi[axis], align);
  SplitPart low = region, high = region;
  low.hi[axis] = plane;
  high.lo[axis] = plane;
  const int low_node = build(split, low, parts / 2, align);
  const int high_node = build(split, high, parts / 2, align);
  split.nodes[index].axis = axis;
  split.nodes[index].plane = plane;
  split.nodes[index].low = low_node;
  split.nodes[index].high = high_node;
  return index;
}

}  // namespace

Split kd_split(const std::array<std::uint32_t, 3>& dims, int parts, std::uint32_t align) {
  if (parts < 1 || parts > 4096 || (parts & (parts - 1)) != 0)
    throw std::invalid_argument("parts must be a power of two from 1 to 4096, got " + std::to_string(parts));
  for (int a = 0; a < 3; ++a)
    if (dims[a] < 2) throw std::invalid_argument("a volume needs at least 2 voxels per axis to be rendered");
  Split split;
  split.volume_dims = dims;
  SplitPart whole;
  whole.hi = {dims[0] - 1, dims[1] - 1, dims[2] - 1};
  build(split, whole, parts, align);
  return split;
}

std::vector<int> front_to_back(const Split& split, const std::array<double, 3>& eye_voxel) {
  std::vector<int> order;
  order.reserve(split.parts.size());
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Split::Node& node = split.nodes[std::size_t(stack.back())];
    stack.pop_back();
    if (node.axis < 0) {
      order.push_back(node.part);
      continue;
    }
    const bool eye_high = eye_voxel[std::size_t(node.axis)] > double(node.plane);
    // Pushed last is visited first: the eye's side.
    stack.push_back(eye_high ? node.low : node.high);
    stack.push_back(eye_high ? node.high : node.low);
  }
  return order;
}

}  // namespace volperf::scene
