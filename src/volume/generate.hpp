#pragma once
// Synthetic volumes that stress the renderer in known ways, deterministic for a given seed.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "volume/io.hpp"
#include "volume/volume.hpp"

namespace volperf::volume {

// phantom         CT-like body (skin, soft tissue, organs, lungs, spine, bones) in air with scanner noise
//                 below the default noise threshold: large empty regions outside and inside (lungs).
// cloud           fractal value noise in [0.15, 1]: dense, no empty space, every brick occupied.
// shell           a thin spherical shell (radius 0.4 x the smallest extent, ~3 % thick): rays cross
//                 it twice and stay transparent, the worst case for early ray termination.
// marschner-lobb  the test signal of Marschner & Lobb (1994), f_M = 6, alpha = 0.25, on [-1, 1]^3
//                 sampled at the lattice points x_i = -1 + 2 i / (n - 1).
// sphere          solid sphere of value 1 and radius sphere_radius_voxels(dims) around the volume's centre.
// Only phantom and cloud depend on the seed; the others are analytic.
const std::vector<std::string>& generator_kinds();

// type: UInt8 (default) or UInt16. Throws Error(Usage) for an unknown kind, float or bad dims.
Volume generate(const std::string& kind, std::array<std::uint32_t, 3> dims, std::uint64_t seed,
                ValueType type = ValueType::UInt8);

// The same voxels written straight to DIR/STEM.raw with STEM.dat and STEM.nhdr describing it, slab by slab on
// every core, in memory of one slab (16 MiB): for volumes larger than memory. The raw file is removed again
// when writing fails. Throws Error(Usage) as generate, Error(Runtime) naming a file that cannot be written.
struct GeneratedFiles {
  WrittenSet files;
  std::string content_hash;
  double seconds = 0;  // wall time
};
GeneratedFiles write_generated(const std::string& kind, std::array<std::uint32_t, 3> dims, std::uint64_t seed,
                               ValueType type, const std::string& dir, const std::string& stem);

// The sphere kind: voxel (i, j, k) has value 1 exactly when its centre (i + 0.5, j + 0.5, k + 0.5) lies
// within this radius of (nx / 2, ny / 2, nz / 2).
double sphere_radius_voxels(std::array<std::uint32_t, 3> dims);

}  // namespace volperf::volume
