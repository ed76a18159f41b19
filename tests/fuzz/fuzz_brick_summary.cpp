// Packed brick summaries as the pass cache stores them (zlib-compressed bytes, scene/summary_io.hpp).
#include <stdexcept>
#include <string>

#include "scene/summary_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf;
  try {
    const auto summary = scene::unpack_brick_summary(std::string(reinterpret_cast<const char*>(data), size));
    if (scene::pack(summary).empty()) __builtin_trap();
  } catch (const std::invalid_argument&) {  // not a packed summary of this format
  }
  return 0;
}
