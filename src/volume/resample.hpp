#pragma once
// A volume file resampled to other dimensions, trilinearly, streamed: the source is read slice by slice and
// the result written slice by slice, in memory of two source slices and one result slice, so real structure
// can be had at sizes no scanner in reach produced (the realistic rungs of `collect --ladder`).
#include <array>
#include <cstdint>
#include <string>

#include "volume/generate.hpp"
#include "volume/io.hpp"

namespace volperf::volume {

// Result voxel (i, j, k) takes the source's trilinear value at (i sx, j sy, k sz), s = (n - 1) / (N - 1) per
// axis (the corners of the two grids coincide; an axis of one voxel samples the source's middle), rounded to
// the source's storage type (uint8, or uint16 for uint16 and float sources). The spacing grows by s, so the
// volume's extent stays the same. Writes DIR/STEM.raw with .dat and .nhdr. Throws Error(Usage) for dims
// outside 1..max_dimension or beyond max_voxels, Error(Input) for a bad source, Error(Runtime) naming a file
// that cannot be written (the raw file is then removed).
GeneratedFiles resample(const Header& source, std::array<std::uint32_t, 3> dims, const std::string& dir,
                        const std::string& stem);

}  // namespace volperf::volume
