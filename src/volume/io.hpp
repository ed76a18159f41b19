#pragma once
// Reading and writing volume files: QVis .dat + raw, NRRD (.nhdr detached, .nrrd attached; raw or gzip),
// and bare .raw described on the command line. Every problem with a file is an Error(Input) (exit 3) whose
// message names the file; a volume is returned only when every voxel was read and checked.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "volume/volume.hpp"

namespace volperf::volume {

// Descriptor of a bare .raw file (x fastest); given with --dims/--type/--endian on the command line.
struct RawSpec {
  std::array<std::uint32_t, 3> dims{0, 0, 0};
  ValueType type = ValueType::UInt8;
  bool big_endian = false;
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
};

// What a descriptor says, before any voxel is read.
struct Header {
  std::string format;       // "qvis", "nrrd" or "raw"
  std::string header_path;  // the file named on the command line
  std::string data_path;    // the file holding the voxels
  std::string encoding = "raw";  // "raw" or "gzip"
  std::uint64_t data_offset = 0;  // bytes to skip in data_path (attached NRRD, NRRD "byte skip")
  bool data_at_end = false;       // NRRD "byte skip: -1": the voxels are the last bytes of the file
  std::array<std::uint32_t, 3> dims{0, 0, 0};
  ValueType type = ValueType::UInt8;
  bool big_endian = false;
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  std::string generator_kind;  // volperf's own .nhdr records how a generated volume was made
  std::uint64_t generator_seed = 0;

  std::uint64_t voxel_count() const { return std::uint64_t(dims[0]) * dims[1] * dims[2]; }
  std::uint64_t voxel_bytes() const { return voxel_count() * bytes_of(type); }
};

// Largest accepted extent per axis and in total; anything beyond is a damaged or mistyped header.
inline constexpr std::uint32_t max_dimension = 65536;
inline constexpr std::uint64_t max_voxels = std::uint64_t(1) << 36;

// Parses the descriptor by extension (.dat, .nhdr, .nrrd; any other file needs a RawSpec) and checks the
// dimensions and that the data file exists. Does not read voxels.
Header read_header(const std::string& path, const std::optional<RawSpec>& raw = std::nullopt);

// The volume a header describes, without voxels: name, paths, format, dims, spacing, types, file bytes and the
// generator (value range and disk bytes are known once the voxels were read: SlabReader).
Volume descriptor(const Header& header);

// read_header, then reads, checks and normalises every voxel (uint8/uint16 kept, float mapped to uint16
// over its [min, max], which are recorded in value_min/value_max).
Volume load(const std::string& path, const std::optional<RawSpec>& raw = std::nullopt);

// Writers for the compact storage (uint8, or uint16 little-endian unless big_endian).
void write_raw(const Volume& volume, const std::string& path, bool big_endian = false);
void write_raw_gzip(const Volume& volume, const std::string& path);
void write_qvis_header(const Volume& volume, const std::string& dat_path, const std::string& raw_name,
                       bool big_endian = false);
void write_nrrd_header(const Volume& volume, const std::string& nhdr_path, const std::string& data_name,
                       const std::string& encoding = "raw", bool big_endian = false);

struct WrittenSet {
  std::string raw, dat, nhdr;
};
// DIR/STEM.raw with STEM.dat and STEM.nhdr both describing it.
WrittenSet write_volume_set(const Volume& volume, const std::string& dir, const std::string& stem);

// Volume headers in a directory, sorted: .nhdr and .nrrd, and .dat where no .nhdr of the same stem exists.
std::vector<std::string> find_volumes(const std::string& dir);

}  // namespace volperf::volume
