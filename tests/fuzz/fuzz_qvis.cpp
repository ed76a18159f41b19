// QVis .dat headers (ObjectFileName, Resolution, Format, SliceThickness, ...) and the raw data they name.
// Input: the header text, a NUL, then the bytes of d.raw (the seeds' headers name d.raw).
#include "fuzz_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf::fuzz;
  const auto [header, voxels] = split_at_nul(data, size);
  write_file("d.raw", voxels);
  read_volume(write_file("h.dat", header));
  return 0;
}
