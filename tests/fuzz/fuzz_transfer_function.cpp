// Transfer-function files (rows "value,r,g,b,a", '#' comments, an optional header line), then the kernel
// table built from what was read, as render and collect build it.
#include "fuzz_support.hpp"
#include "core/error.hpp"
#include "scene/transfer_function.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf;
  try {
    const auto tf = scene::load_transfer_function(
        fuzz::write_file("tf.csv", std::string_view(reinterpret_cast<const char*>(data), size)));
    (void)tf.kernel_table(scene::kernel_table_size, 0.5);
    (void)tf.average_alpha();
  } catch (const Error&) {  // Error(Input) naming the file and line
  }
  return 0;
}
