// The GPU catalog CSV (`plan --catalog FILE` and the shipped db/catalog), parsed from its text.
#include <string_view>

#include "core/error.hpp"
#include "plan/catalog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf;
  try {
    (void)plan::parse_catalog(std::string_view(reinterpret_cast<const char*>(data), size), "catalog.csv");
  } catch (const Error&) {  // Error(Input) naming the file and line
  }
  return 0;
}
