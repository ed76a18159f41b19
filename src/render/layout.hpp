#pragma once
// How the ray-casting kernels read a volume: its device layout ("volume path"). Each path is a trade of
// device memory against work per sample, so the one a run used is recorded with it (render --json,
// the collector's config_result.volume_path) and timings of different paths are told apart.
//   plain  the voxels as stored: 1 (uint8) or 2 (uint16) bytes per voxel; the packet kernel gathers a
//          voxel and its +x neighbour per 32-bit word, 4 gathers per trilinear sample.
//   pairs  uint8 only, packet kernel only: 2 bytes per voxel, each 16-bit word a voxel and its +y
//          neighbour, so one unaligned 32-bit word is a slice's 2x2 footprint: 2 gathers per sample.
//   image  scalar kernel only, on devices with image support: a 3D image (R, unorm8/unorm16) read
//          through the texture units with the sampler's filtering; 1 or 2 bytes per voxel.
#include <cstdint>
#include <string>
#include <vector>

#include "device/session.hpp"
#include "volume/volume.hpp"

namespace volperf::render {

enum class VolumePath { Plain, Pairs, Image };

std::string to_string(VolumePath path);               // plain, pairs, image
VolumePath parse_volume_path(const std::string& text);  // throws std::invalid_argument
// Device bytes per voxel of a path for a voxel type (buffers add 8 bytes of padding in all).
int bytes_per_voxel(VolumePath path, volume::ValueType storage);

// The voxels as stored plus 8 zero bytes, so a 32-bit word read at the last voxel stays in the buffer.
cl::Buffer upload_plain(device::Session& session, const volume::Volume& v, std::uint64_t& bytes);
// uint8 y-pairs: word i = voxel i | voxel (x, min(y + 1, ny - 1), z) << 8, plus padding.
cl::Buffer upload_pairs(device::Session& session, const volume::Volume& v, std::uint64_t& bytes);
// A float RGBA table (4 per entry, 0..1) as one 64-bit word per entry: unorm16, R in the low bits.
std::vector<cl_ulong> pack_unorm16(const std::vector<float>& rgba);
cl::Image3D upload_image(device::Session& session, const volume::Volume& v, std::uint64_t& bytes);

}  // namespace volperf::render
