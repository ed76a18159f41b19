// `volperf import`: DEVICES.csv and TIMINGS.csv in both timing layouts (plain and AIWC), validated before any
// database is opened (store/external.hpp). Input: a first byte choosing the layout (even plain, odd AIWC),
// the devices file, a NUL, then the timings file.
#include "fuzz_support.hpp"
#include "core/error.hpp"
#include "store/external.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf;
  if (size == 0) return 0;
  const auto format = (data[0] & 1) ? store::TimingFormat::Aiwc : store::TimingFormat::Plain;
  const auto [devices, timings] = fuzz::split_at_nul(data + 1, size - 1);
  try {
    (void)store::read_external(fuzz::write_file("devices.csv", devices), fuzz::write_file("timings.csv", timings),
                               format);
  } catch (const Error&) {  // Error(Input) naming the file and line
  }
  return 0;
}
