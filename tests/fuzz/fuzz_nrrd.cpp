// NRRD headers: detached (.nhdr naming d.raw or d.raw.gz) and attached (.nrrd, the voxels after the header's
// blank line), raw and gzip, byte skip, endianness. Input: a first byte choosing detached (even) or attached
// (odd); for detached, the header text, a NUL, then the data file's bytes (written as d.raw and d.raw.gz).
#include "fuzz_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf::fuzz;
  if (size == 0) return 0;
  if (data[0] & 1) {
    read_volume(write_file("h.nrrd", std::string_view(reinterpret_cast<const char*>(data + 1), size - 1)));
    return 0;
  }
  const auto [header, voxels] = split_at_nul(data + 1, size - 1);
  write_file("d.raw", voxels);
  write_file("d.raw.gz", voxels);
  read_volume(write_file("h.nhdr", header));
  return 0;
}
