#include "scene/work_split.hpp"

#include <chrono>
#include <stdexcept>

namespace volperf::scene {
namespace {

template <class T>
std::vector<T> copy_box(const volume::Volume& v, const std::vector<T>& data, const SplitPart& p) {
  const auto d = p.voxel_dims();
  std::vector<T> out;
  out.reserve(p.voxels());
  for (std::uint32_t z = p.lo[2]; z <= p.hi[2]; ++z)
    for (std::uint32_t y = p.lo[1]; y <= p.hi[1]; ++y) {
      const auto row = data.begin() + std::ptrdiff_t(v.index(p.lo[0], y, z));
      out.insert(out.end(), row, row + d[0]);
    }
  return out;
}

}  // namespace

volume::Volume extract_part(const volume::Volume& v, const SplitPart& p) {
  for (int a = 0; a < 3; ++a)
    if (p.lo[a] > p.hi[a] || p.hi[a] >= v.dims[a]) throw std::invalid_argument("split part outside the volume");
  volume::Volume out;
  out.name = v.name;
  out.format = v.format;
  out.dims = p.voxel_dims();
  out.spacing = v.spacing;
  out.source_type = v.source_type;
  out.value_min = v.value_min, out.value_max = v.value_max;
  out.storage = v.storage;
  if (v.storage == volume::ValueType::UInt8) out.data8 = copy_box(v, v.data8, p);
  else out.data16 = copy_box(v, v.data16, p);
  out.file_bytes = out.voxel_count() * volume::bytes_of(v.source_type);
  return out;
}

SplitWorkEstimate estimate_split_work(const volume::Volume& v, const Split& split, const std::vector<RenderConfig>& frames,
                                      int resolution) {
  if (split.volume_dims != v.dims) throw std::invalid_argument("the split is of another volume's dimensions");
  const auto start = std::chrono::steady_clock::now();
  SplitWorkEstimate out;
  if (split.parts.size() == 1) {
    out.parts.push_back(estimate_work(v, frames, resolution));  // the whole volume, no copy
  } else {
    for (const SplitPart& p : split.parts) {
      const volume::Volume part = extract_part(v, p);
      const PartPlacement placement{v.dims, p.lo};
      out.parts.push_back(estimate_placed_work(part, frames, &placement, resolution));
    }
  }
  out.estimate_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace volperf::scene
