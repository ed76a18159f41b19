#pragma once
// Internal to src/volume: the voxel bytes of a checked header, exactly voxel_bytes() of them.
#include <cstdint>
#include <vector>

#include "volume/io.hpp"

namespace volperf::volume::detail {

// disk_bytes receives the bytes the voxels take on disk (the compressed size for gzip).
std::vector<std::uint8_t> read_voxel_bytes(const Header& header, std::uint64_t& disk_bytes);

// Turns checked bytes into the compact volume: uint8/uint16 as they are (byte-swapped when big-endian),
// float rejected on NaN/Inf, else mapped to uint16 over its [min, max].
Volume decode(const Header& header, std::vector<std::uint8_t>&& bytes);

}  // namespace volperf::volume::detail
