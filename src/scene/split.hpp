#pragma once
// Sort-last parallel volume rendering splits the volume into parts, renders each on its own device and
// composites the partial images in view order. This is the split's geometry, below render so that the
// planner can estimate each part's work and memory without a device.
//
// The split is a kd-tree: each node halves the longer sample extent of its region on a voxel plane
// aligned to `align` voxels where it can (so a part's bricks are the whole volume's bricks), until there
// are N leaves. Sample regions are in the whole volume's voxel coordinates (voxel centres at integers, the
// rendered box [0, dims - 1]); neighbouring parts share their plane. A part holds the voxels lo..hi
// inclusive: the plane's voxels appear in both neighbours, the ghost layer trilinear sampling needs.
// A ray crosses an axis-aligned plane at most once, so the tree gives one front-to-back order of the parts
// that is right for every pixel of a perspective camera (front_to_back).
#include <array>
#include <cstdint>
#include <vector>

namespace volperf::scene {

struct SplitPart {
  std::array<std::uint32_t, 3> lo{0, 0, 0};  // first voxel (and the sample region's low plane)
  std::array<std::uint32_t, 3> hi{0, 0, 0};  // last voxel (and the sample region's high plane), inclusive
  std::array<std::uint32_t, 3> voxel_dims() const;  // hi - lo + 1
  std::uint64_t voxels() const;                      // voxels the part holds, ghost layer included
};

struct Split {
  struct Node {
    int axis = -1;          // -1 for a leaf
    std::uint32_t plane = 0;  // the split plane (voxel coordinate) of an inner node
    int low = -1, high = -1;  // children (indices into nodes): sample region below / above the plane
    int part = -1;            // the leaf's index into parts
  };
  std::array<std::uint32_t, 3> volume_dims{0, 0, 0};
  std::vector<SplitPart> parts;  // leaves, in the tree's low-to-high order
  std::vector<Node> nodes;       // nodes[0] is the root
};

// The kd-split of a dims[0] x dims[1] x dims[2] volume into `parts` parts. `parts` must be a power of two
// from 1 to 4096; a part's sample extent along a split axis is at least 1 voxel (2 voxels held). Throws
// std::invalid_argument naming the problem when the volume is too small for that many parts.
// parts = 1 is the whole volume: lo = 0, hi = dims - 1.
Split kd_split(const std::array<std::uint32_t, 3>& dims, int parts, std::uint32_t align = 16);

// The parts in front-to-back order seen from `eye_voxel` (the eye in the whole volume's voxel
// coordinates, scene::Camera::world_to_voxel of its eye_world): at each node the child on the eye's side
// of the plane comes first (an eye on the plane: either order is right, the low child is taken).
std::vector<int> front_to_back(const Split& split, const std::array<double, 3>& eye_voxel);

}  // namespace volperf::scene
