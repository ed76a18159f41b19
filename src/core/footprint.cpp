#include "core/footprint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace volperf {

double voxels_per_pixel(std::array<std::int64_t, 3> dims, std::array<double, 3> spacing, double fov_y_deg,
                        double distance, int image_height, int downsample) {
  if (image_height <= 0 || downsample <= 0 || !(distance > 0) || !(fov_y_deg > 0))
    return std::numeric_limits<double>::quiet_NaN();
  double half_extent = 0;
  std::array<double, 3> voxel{};
  for (int a = 0; a < 3; ++a) {
    if (dims[a] <= 0 || !(spacing[a] > 0)) return std::numeric_limits<double>::quiet_NaN();
    // The level's voxel count as downsample() makes it (ceil), its voxels `downsample` times larger.
    const double level_dim = double((dims[a] + downsample - 1) / downsample);
    voxel[a] = spacing[a] * downsample;
    half_extent = std::max(half_extent, 0.5 * (level_dim - 1.0) * voxel[a]);
  }
  const double pixel = 2.0 * std::tan(fov_y_deg * std::numbers::pi / 360.0) * distance * half_extent / image_height;
  return (pixel / voxel[0] + pixel / voxel[1] + pixel / voxel[2]) / 3.0;
}

}  // namespace volperf
