#pragma once
// Shared by the QVis and NRRD header parsers (internal to src/volume).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "volume/io.hpp"

namespace volperf::volume::detail {

Header parse_qvis(const std::string& path);
Header parse_nrrd(const std::string& path);

std::vector<std::string> split_words(const std::string& text);

// Three sizes from "64 64 64"; zero, absurd, malformed or missing sizes fail naming file, line and field.
std::array<std::uint32_t, 3> parse_dims(const std::string& file, long line, const std::string& field,
                                        const std::string& value);
void check_dims(const std::string& file, long line, const std::string& field,
                const std::array<std::uint64_t, 3>& dims);
// Three positive finite spacings.
std::array<double, 3> parse_spacing(const std::string& file, long line, const std::string& field,
                                    const std::string& value);

// A data file named in a header is relative to the header's directory unless absolute.
std::string resolve_beside(const std::string& header_path, const std::string& name);

std::string describe(const Header& header);  // "64x64x64 uint8"

}  // namespace volperf::volume::detail
