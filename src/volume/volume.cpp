#include "volume/volume.hpp"

namespace volperf::volume {

std::string to_string(ValueType t) {
  switch (t) {
    case ValueType::UInt8: return "uint8";
    case ValueType::UInt16: return "uint16";
    default: return "float";
  }
}

unsigned bits_of(ValueType t) {
  switch (t) {
    case ValueType::UInt8: return 8;
    case ValueType::UInt16: return 16;
    default: return 32;
  }
}

unsigned bytes_of(ValueType t) { return bits_of(t) / 8; }

std::optional<ValueType> parse_value_type(const std::string& name) {
  if (name == "uint8" || name == "uchar") return ValueType::UInt8;
  if (name == "uint16" || name == "ushort") return ValueType::UInt16;
  if (name == "float" || name == "float32") return ValueType::Float32;
  return std::nullopt;
}

}  // namespace volperf::volume
