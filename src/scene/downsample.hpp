#pragma once
#include "volume/volume.hpp"

namespace volperf::scene {

// The volume averaged over factor^3 blocks (blocks cut by the far faces average the voxels they have),
// dims ceil(dims / factor), spacing times factor. factor 1 returns a copy.
volume::Volume downsample(const volume::Volume& volume, int factor);

}  // namespace volperf::scene
