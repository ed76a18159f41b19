#pragma once
// --dims, --type, --endian and --spacing: how a bare raw volume file is described on the command line, one
// parser for every command that reads volumes (render, volumes inspect, volumes add).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "volume/io.hpp"

namespace volperf::cli {

struct RawOptions {
  std::vector<std::uint32_t> dims;
  std::string type, endian;
  std::vector<double> spacing;
};

void add_raw_options(CLI::App* cmd, RawOptions& o);
// The raw description the options give, or nullopt when none was given. Usage errors (exit 2): --endian or
// --spacing without --dims and --type, one of those two without the other, a spacing not finite and > 0.
std::optional<volume::RawSpec> raw_spec(const RawOptions& o);

}  // namespace volperf::cli
