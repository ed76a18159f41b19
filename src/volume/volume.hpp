#pragma once
// A volume as the renderer and the statistics see it: a dense 3D grid, x fastest, z slowest, stored
// compactly as uint8 or uint16 (float sources are mapped to uint16 from their recorded min/max).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace volperf::volume {

enum class ValueType { UInt8, UInt16, Float32 };
std::string to_string(ValueType type);  // "uint8", "uint16", "float"
unsigned bits_of(ValueType type);       // 8, 16, 32
// Bytes per voxel of the compact representation a device holds for data of type `source`: 1 for uint8,
// 2 for uint16 and for float (mapped to 16 bits when read).
inline unsigned storage_bytes_per_voxel(ValueType source) { return source == ValueType::UInt8 ? 1 : 2; }
unsigned bytes_of(ValueType type);      // 1, 2, 4
// "uint8"/"uchar", "uint16"/"ushort", "float"/"float32"; nullopt for anything else.
std::optional<ValueType> parse_value_type(const std::string& name);

struct Volume {
  std::string name;         // data set name (file stem or generator kind)
  std::string source_path;  // header or data file it was read from; empty for in-memory volumes
  std::string format;       // "qvis", "nrrd", "raw" or "generated"
  std::array<std::uint32_t, 3> dims{0, 0, 0};
  std::array<double, 3> spacing{1.0, 1.0, 1.0};  // SliceThickness / NRRD spacings
  ValueType source_type = ValueType::UInt8;       // as stored in the file
  std::uint64_t file_bytes = 0;  // uncompressed voxel bytes the descriptor implies (dims x bytes per voxel)
  double value_min = 0, value_max = 0;             // range of the source values
  std::string data_path;         // file holding the voxels (the header itself for attached NRRD)
  std::string encoding = "raw";  // "raw" or "gzip" on disk
  std::uint64_t disk_bytes = 0;  // voxel bytes as stored on disk (compressed size for gzip); 0 if generated
  std::string generator_kind;    // set for generated volumes (also read back from volperf's .nhdr)
  std::uint64_t generator_seed = 0;

  ValueType storage = ValueType::UInt8;  // UInt8 or UInt16 only
  std::vector<std::uint8_t> data8;       // used when storage == UInt8
  std::vector<std::uint16_t> data16;     // used when storage == UInt16

  std::uint64_t voxel_count() const { return std::uint64_t(dims[0]) * dims[1] * dims[2]; }
  std::uint64_t index(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    return (std::uint64_t(z) * dims[1] + y) * dims[0] + x;
  }
  // Voxel value mapped to 0..1 (uint8 / 255, uint16 / 65535).
  float normalized(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    const std::uint64_t i = index(x, y, z);
    return storage == ValueType::UInt8 ? data8[i] * (1.0f / 255.0f) : data16[i] * (1.0f / 65535.0f);
  }
  // Bytes of the compact representation uploaded to a device.
  std::uint64_t storage_bytes() const { return voxel_count() * storage_bytes_per_voxel(storage); }
};

}  // namespace volperf::volume
