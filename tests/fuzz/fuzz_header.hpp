#pragma once
// The QVis and NRRD harnesses: a header and its data file, then every voxel read as `load` reads them.
#include "fuzz_support.hpp"
#include "core/error.hpp"
#include "volume/io.hpp"

namespace volperf::fuzz {

// Reads the voxels only of volumes of at most 4 MiB: the header's own size checks allow 2^36 voxels, and
// reading those is a valid (slow) request, not a parser defect.
inline void read_volume(const std::string& header_path) {
  try {
    const volume::Header header = volume::read_header(header_path);
    if (header.voxel_bytes() <= (std::uint64_t(4) << 20)) (void)volume::load(header_path);
  } catch (const Error&) {
    // Every problem with a file is an Error(Input) naming it (volume/io.hpp).
  }
}

}  // namespace volperf::fuzz
