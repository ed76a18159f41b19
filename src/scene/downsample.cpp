#include "scene/downsample.hpp"

#include <algorithm>
#include <cmath>

namespace volperf::scene {
namespace {

template <class T>
std::vector<T> average_blocks(const volume::Volume& v, const std::vector<T>& in, int f,
                              const std::array<std::uint32_t, 3>& out_dims) {
  std::vector<T> out(std::size_t(out_dims[0]) * out_dims[1] * out_dims[2]);
  for (std::uint32_t z = 0; z < out_dims[2]; ++z)
    for (std::uint32_t y = 0; y < out_dims[1]; ++y)
      for (std::uint32_t x = 0; x < out_dims[0]; ++x) {
        double sum = 0;
        int n = 0;
        for (std::uint32_t zz = z * f; zz < std::min<std::uint32_t>((z + 1) * f, v.dims[2]); ++zz)
          for (std::uint32_t yy = y * f; yy < std::min<std::uint32_t>((y + 1) * f, v.dims[1]); ++yy)
            for (std::uint32_t xx = x * f; xx < std::min<std::uint32_t>((x + 1) * f, v.dims[0]); ++xx) {
              sum += in[v.index(xx, yy, zz)];
              ++n;
            }
        out[(std::size_t(z) * out_dims[1] + y) * out_dims[0] + x] = T(std::lround(sum / n));
      }
  return out;
}

}  // namespace

volume::Volume downsample(const volume::Volume& v, int f) {
  if (f <= 1) return v;
  volume::Volume out;  // metadata copied field by field so the voxels are not copied first
  out.source_path = v.source_path;
  out.format = v.format;
  out.source_type = v.source_type;
  out.file_bytes = v.file_bytes;
  out.value_min = v.value_min;
  out.value_max = v.value_max;
  out.storage = v.storage;
  for (int a = 0; a < 3; ++a) {
    out.dims[a] = (v.dims[a] + f - 1) / f;
    out.spacing[a] = v.spacing[a] * f;
  }
  if (v.storage == volume::ValueType::UInt8) {
    out.data8 = average_blocks(v, v.data8, f, out.dims);
  } else {
    out.data16 = average_blocks(v, v.data16, f, out.dims);
  }
  out.name = v.name + "/" + std::to_string(f);
  return out;
}

}  // namespace volperf::scene
