// Whether a volume can be uploaded to a device at all: checked before a render, so an oversized data set
// is a clear input error rather than an OpenCL allocation failure half-way through a run.
#include "render/device_fit.hpp"

#include "core/error.hpp"

namespace volperf::render {

namespace {

std::string extent(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  return std::to_string(x) + "x" + std::to_string(y) + "x" + std::to_string(z);
}

}  // namespace

void check_fits_device(const volume::Volume& v, const device::DeviceInfo& d, bool check_image) {
  const std::string file = v.source_path.empty() ? v.name : v.source_path;
  const std::string shown = extent(v.dims[0], v.dims[1], v.dims[2]);
  const std::string device = "device '" + d.name + "' (" + d.selector() + ")";
  // Without image support the renderer samples from a buffer, so only the allocation limit applies.
  if (check_image && d.image_support) {
    for (int a = 0; a < 3; ++a)
      if (v.dims[a] > d.image3d_max[a])
        fail_input(file, "volume " + shown + " exceeds the 3D image limit " +
                             extent(d.image3d_max[0], d.image3d_max[1], d.image3d_max[2]) + " of " + device);
  }
  const std::string need = "volume " + shown + " needs " + std::to_string(v.storage_bytes()) + " bytes as " +
                           volume::to_string(v.storage);
  if (d.max_alloc_bytes && v.storage_bytes() > d.max_alloc_bytes)
    fail_input(file, need + " but " + device + " allows at most " + std::to_string(d.max_alloc_bytes) +
                         " bytes in one allocation");
  if (d.global_mem_bytes && v.storage_bytes() > d.global_mem_bytes)
    fail_input(file, need + " but " + device + " has " + std::to_string(d.global_mem_bytes) +
                         " bytes of global memory");
}

}  // namespace volperf::render
