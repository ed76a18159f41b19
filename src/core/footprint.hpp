#pragma once
// How many voxels one pixel's footprint spans where the rays cross the volume's centre: the sampling
// density that decides how much neighbouring rays share of the caches. Near 0.3 every voxel is sampled
// by several neighbouring rays and a gather mostly hits lines its neighbours brought in; above 1 each
// ray reads voxels no other ray reads. The work-based unseen-volume model scales its per-sample cost by
// it (model/work_rates.cpp), so one definition serves the collected rows (store/work.cpp) and the
// estimate of a volume never rendered (scene/work.cpp).
//
// The camera is volperf's orbit camera (scene/camera.cpp): the eye at `distance` half-extents from the
// centre, the half-extent being the largest of 0.5 x (dim - 1) x spacing over the axes of the rendered
// level (`downsample` > 1 renders a level with dims / downsample voxels of downsample x spacing).
#include <array>
#include <cstdint>

namespace volperf {

// Mean over the three axes of (world size of a pixel at the centre) / (voxel size along the axis).
// Requires positive dims, spacings, height and downsample; returns NaN otherwise.
double voxels_per_pixel(std::array<std::int64_t, 3> dims, std::array<double, 3> spacing, double fov_y_deg,
                        double distance, int image_height, int downsample = 1);

}  // namespace volperf
