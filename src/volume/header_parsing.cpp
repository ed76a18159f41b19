#include "volume/header_parsing.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/error.hpp"

namespace volperf::volume::detail {

std::vector<std::string> split_words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

static std::string where(const std::string& file, long line, const std::string& problem) {
  return line > 0 ? at(file, line, problem) : at(file, problem);
}

void check_dims(const std::string& file, long line, const std::string& field, const std::array<std::uint64_t, 3>& d) {
  const std::string shown = std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
  if (d[0] == 0 || d[1] == 0 || d[2] == 0)
    throw Error(ErrorKind::Input, where(file, line, "zero dimension " + shown + " in " + field));
  const bool too_long = d[0] > max_dimension || d[1] > max_dimension || d[2] > max_dimension;
  if (too_long || d[0] * d[1] * d[2] > max_voxels)
    throw Error(ErrorKind::Input, where(file, line,
                                        "absurd dimensions " + shown + " in " + field + " (at most " +
                                            std::to_string(max_dimension) + " per axis and 2^36 voxels)"));
}

std::array<std::uint32_t, 3> parse_dims(const std::string& file, long line, const std::string& field,
                                        const std::string& value) {
  const auto words = split_words(value);
  if (words.size() != 3)
    throw Error(ErrorKind::Input, where(file, line, field + " needs three sizes, found '" + value + "'"));
  std::array<std::uint64_t, 3> d{};
  for (int a = 0; a < 3; ++a) {
    const std::string& w = words[a];
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), d[a]);
    // Sizes too large for 64 bits are still absurd dimensions, not malformed ones.
    if (ec == std::errc::result_out_of_range) d[a] = std::uint64_t(-1);
    else if (ec != std::errc() || end != w.data() + w.size())
      throw Error(ErrorKind::Input, where(file, line, field + ": '" + w + "' is not a size"));
  }
  check_dims(file, line, field, d);
  return {std::uint32_t(d[0]), std::uint32_t(d[1]), std::uint32_t(d[2])};
}

std::array<double, 3> parse_spacing(const std::string& file, long line, const std::string& field,
                                    const std::string& value) {
  const auto words = split_words(value);
  if (words.size() != 3)
    throw Error(ErrorKind::Input, where(file, line, field + " needs three spacings, found '" + value + "'"));
  std::array<double, 3> s{};
  for (int a = 0; a < 3; ++a) {
    const std::string& w = words[a];
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), s[a]);
    if (ec != std::errc() || end != w.data() + w.size() || !std::isfinite(s[a]) || s[a] <= 0)
      throw Error(ErrorKind::Input, where(file, line, field + ": '" + w + "' is not a positive spacing"));
  }
  return s;
}

std::string resolve_beside(const std::string& header_path, const std::string& name) {
  const std::filesystem::path p(name);
  if (p.is_absolute()) return name;
  const auto dir = std::filesystem::path(header_path).parent_path();
  return dir.empty() ? name : (dir / p).string();
}

std::string describe(const Header& h) {
  return std::to_string(h.dims[0]) + "x" + std::to_string(h.dims[1]) + "x" + std::to_string(h.dims[2]) + " " +
         to_string(h.type);
}

}  // namespace volperf::volume::detail
