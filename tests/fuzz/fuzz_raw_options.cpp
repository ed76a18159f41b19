// The bare-raw command-line options (--dims, --type, --endian, --spacing) as CLI11 parses them for render,
// volumes inspect and volumes add, then the raw file they describe. Input: the arguments, one per line, a
// NUL, then the bytes of the raw file.
#include <CLI/CLI.hpp>
#include <vector>

#include "cli/raw_options.hpp"
#include "fuzz_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace volperf;
  const auto [arguments, voxels] = fuzz::split_at_nul(data, size);
  std::vector<std::string> args;
  for (std::size_t start = 0; start <= arguments.size();) {
    const auto end = std::min(arguments.find('\n', start), arguments.size());
    args.emplace_back(arguments.substr(start, end - start));
    start = end + 1;
  }
  // CLI11 takes arguments last first.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  CLI::App app("fuzz");
  cli::RawOptions options;
  cli::add_raw_options(&app, options);
  try {
    app.parse(reversed);
    const auto spec = cli::raw_spec(options);
    const std::string path = fuzz::write_file("d.raw", voxels);
    if (!spec) return 0;
    const volume::Header header = volume::read_header(path, spec);
    if (header.voxel_bytes() <= (std::uint64_t(4) << 20)) (void)volume::load(path, spec);
  } catch (const CLI::ParseError&) {  // the command line is wrong: exit 2 (cli/app.cpp)
  } catch (const Error&) {            // usage (exit 2) or the file (exit 3)
  }
  return 0;
}
