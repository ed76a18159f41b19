// Workload files (plan --workload): any JSON through parse_workload, which names the field of every problem.
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "plan/workload.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf;
  const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;  // load_workload says "not JSON" before parsing
  try {
    (void)plan::parse_workload(j, "mix.json");
  } catch (const Error&) {  // Error(Input) naming the file and field
  }
  return 0;
}
