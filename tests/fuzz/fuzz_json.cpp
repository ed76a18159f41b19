// The JSON volperf reads back from databases (a merged database comes from another machine): a render
// configuration (with its transfer function) and a cached work estimate. Input: a first byte choosing the
// reader (even configuration, odd estimate), then the JSON text.
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "scene/config.hpp"
#include "scene/summary_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf;
  if (size == 0) return 0;
  const auto j = nlohmann::json::parse(data + 1, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  if (data[0] & 1) {
    try {
      (void)scene::work_estimate_from_json(j);
    } catch (const nlohmann::json::exception&) {  // its contract (scene/summary_io.hpp)
    }
  } else {
    try {
      (void)scene::canonical_json(scene::from_json(j));
    } catch (const std::invalid_argument&) {  // its contract (scene/config.hpp), naming the field
    }
  }
  return 0;
}
