#pragma once
// Object-order empty-space skipping: the volume is cut into bricks of brick_size^3 voxels with the value
// range each brick's samples can produce, and a brick is visible when the configuration (transfer
// function, noise threshold or iso value) makes any value in that range visible. The kernel walks the
// brick grid along each ray (3D DDA) and skips invisible bricks wherever they are on the ray.
#include <array>
#include <cstdint>
#include <vector>

#include "scene/config.hpp"
#include "volume/volume.hpp"

namespace volperf::scene {

struct BrickGrid {
  int brick_size = 16;
  std::array<std::uint32_t, 3> volume_dims{0, 0, 0};
  std::array<std::uint32_t, 3> dims{0, 0, 0};  // bricks per axis: floor((volume_dims - 1) / brick_size) + 1
  // Normalised min/max of the voxels that trilinear or nearest sampling reads for a sample point inside
  // the brick: voxels brick_size*b .. brick_size*(b+1) per axis (one voxel of apron on the high side).
  std::vector<float> min, max;

  std::size_t count() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
  std::size_t index(std::uint32_t bx, std::uint32_t by, std::uint32_t bz) const {
    return (std::size_t(bz) * dims[1] + by) * dims[0] + bx;
  }
  // Sample region of brick i in voxel coordinates: [lo, hi) per axis, clipped to the box [0, dims - 1].
  std::array<double, 6> bounds(std::size_t i) const;
  // Voxels of brick i in the partition of the volume into bricks (no apron): what it adds to a working set.
  std::uint64_t voxels(std::size_t i) const;
};

// The working set: bytes of the bricks flagged in `touched` (one flag per brick), at the stored voxel size.
std::uint64_t working_set_bytes(const BrickGrid& grid, const std::vector<std::uint8_t>& touched, int bytes_per_voxel);

BrickGrid build_brick_grid(const volume::Volume& volume, int brick_size);

// 1 for every brick whose value range the configuration makes visible, else 0. DVR uses the same table
// the kernel reads (so skipping never drops a sample the kernel would have composited); MIP and LOS a
// brick whose maximum reaches the noise threshold; iso a brick whose range contains the iso value.
std::vector<std::uint8_t> brick_visibility(const BrickGrid& grid, const RenderConfig& config);

// The part of a configuration visibility depends on; equal keys give equal visibility.
std::string visibility_key(const RenderConfig& config);

}  // namespace volperf::scene
