#include "cli/raw_options.hpp"

#include <cmath>

#include "core/error.hpp"

namespace volperf::cli {

void add_raw_options(CLI::App* cmd, RawOptions& o) {
  cmd->add_option("--dims", o.dims, "bare raw file: size X Y Z (x fastest)")->expected(3);
  cmd->add_option("--type", o.type, "bare raw file: uint8, uint16 or float")
      ->check(CLI::IsMember({"uint8", "uint16", "float"}));
  cmd->add_option("--endian", o.endian, "bare raw file: little (default) or big")
      ->check(CLI::IsMember({"little", "big"}));
  cmd->add_option("--spacing", o.spacing, "bare raw file: voxel spacing X Y Z (default 1 1 1)")->expected(3);
}

std::optional<volume::RawSpec> raw_spec(const RawOptions& o) {
  if (o.dims.empty() && o.type.empty() && o.endian.empty() && o.spacing.empty()) return std::nullopt;
  if (o.dims.size() != 3 || o.type.empty()) fail_usage("a bare raw file needs both --dims X Y Z and --type T");
  volume::RawSpec spec;
  spec.dims = {o.dims[0], o.dims[1], o.dims[2]};
  spec.type = *volume::parse_value_type(o.type);
  spec.big_endian = o.endian == "big";
  if (!o.spacing.empty()) spec.spacing = {o.spacing[0], o.spacing[1], o.spacing[2]};
  for (double s : spec.spacing)
    if (!(s > 0) || !std::isfinite(s)) fail_usage("--spacing values must be positive and finite");
  return spec;
}

}  // namespace volperf::cli
