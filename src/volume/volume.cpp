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

}  // namespace volperf::volume
