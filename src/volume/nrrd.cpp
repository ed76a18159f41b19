// NRRD headers (teem's format, NRRD0001..NRRD0005): "field: value" lines, "key:=value" pairs and
// comments up to a blank line; an attached .nrrd has its data right after that line, a detached .nhdr
// names it in "data file". volperf reads 3D uint8/uint16/float with raw or gzip encoding.
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/util.hpp"
#include "volume/header_parsing.hpp"

namespace volperf::volume::detail {

namespace {

ValueType parse_type(const std::string& file, long line, const std::string& value) {
  const std::string v = util::to_lower(value);
  if (v == "uchar" || v == "unsigned char" || v == "uint8" || v == "uint8_t") return ValueType::UInt8;
  if (v == "ushort" || v == "unsigned short" || v == "unsigned short int" || v == "uint16" || v == "uint16_t")
    return ValueType::UInt16;
  if (v == "float") return ValueType::Float32;
  fail_input(file, line, "unsupported NRRD type '" + value + "'; expected uint8, uint16 or float");
}

std::string parse_encoding(const std::string& file, long line, const std::string& value) {
  const std::string v = util::to_lower(value);
  if (v == "raw") return "raw";
  if (v == "gzip" || v == "gz") return "gzip";
  fail_input(file, line, "unsupported NRRD encoding '" + value + "'; expected raw or gzip");
}

// "space directions: (1,0,0) (0,1,0) (0,0,2.5)": the spacing along each axis is the vector's length.
std::array<double, 3> parse_directions(const std::string& file, long line, const std::string& value) {
  std::string numbers = value;
  for (char& c : numbers)
    if (c == '(' || c == ')' || c == ',') c = ' ';
  const auto words = split_words(numbers);
  if (words.size() != 9) fail_input(file, line, "space directions needs three 3-vectors, found '" + value + "'");
  std::array<double, 3> s{};
  for (int a = 0; a < 3; ++a) {
    double sum = 0;
    for (int c = 0; c < 3; ++c) {
      const double x = std::strtod(words[a * 3 + c].c_str(), nullptr);
      sum += x * x;
    }
    s[a] = std::sqrt(sum);
    if (!std::isfinite(s[a]) || s[a] <= 0) fail_input(file, line, "space directions: axis " + std::to_string(a) +
                                                                      " has no positive length");
  }
  return s;
}

}  // namespace

Header parse_nrrd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_input(path, "cannot read");
  Header h;
  h.format = "nrrd";
  h.header_path = path;
  std::string text;
  if (!std::getline(in, text) || text.rfind("NRRD000", 0) != 0)
    fail_input(path, 1, "not a NRRD header (line 1 must be NRRD0001..NRRD0005)");
  std::map<std::string, long> seen;
  bool blank_line = false;
  long line = 1;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.empty()) {
      blank_line = true;
      break;
    }
    if (text[0] == '#') continue;
    const auto kv = text.find(":=");
    const auto colon = text.find(": ");
    if (kv != std::string::npos && (colon == std::string::npos || kv < colon)) {
      if (util::trim(text.substr(0, kv)) == "volperf_generator") {
        const auto words = split_words(text.substr(kv + 2));
        if (!words.empty()) h.generator_kind = words[0];
        if (words.size() > 1 && words[1].rfind("seed=", 0) == 0)
          h.generator_seed = std::strtoull(words[1].c_str() + 5, nullptr, 10);
      }
      continue;
    }
    if (colon == std::string::npos) fail_input(path, line, "expected 'field: value', found '" + text + "'");
    const std::string field = util::to_lower(util::trim(text.substr(0, colon)));
    const std::string value = util::trim(text.substr(colon + 2));
    if (!seen.emplace(field, line).second) fail_input(path, line, "duplicate field '" + field + "'");
    if (field == "type") {
      h.type = parse_type(path, line, value);
    } else if (field == "dimension") {
      if (value != "3") fail_input(path, line, "dimension " + value + " is not supported; volperf reads 3D volumes");
    } else if (field == "sizes") {
      h.dims = parse_dims(path, line, "sizes", value);
    } else if (field == "spacings") {
      h.spacing = parse_spacing(path, line, "spacings", value);
    } else if (field == "space directions") {
      h.spacing = parse_directions(path, line, value);
    } else if (field == "endian") {
      if (value != "little" && value != "big") fail_input(path, line, "endian must be little or big, not '" + value + "'");
      h.big_endian = value == "big";
    } else if (field == "encoding") {
      h.encoding = parse_encoding(path, line, value);
    } else if (field == "data file" || field == "datafile") {
      if (value.rfind("LIST", 0) == 0 || split_words(value).size() != 1)
        fail_input(path, line, "multi-file data ('" + value + "') is not supported");
      h.data_path = resolve_beside(path, value);
    } else if (field == "byte skip") {
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), h.data_offset);
      if (value == "-1") h.data_at_end = true;
      else if (ec != std::errc() || end != value.data() + value.size())
        fail_input(path, line, "byte skip must be -1 or a byte count, not '" + value + "'");
    } else if (field == "line skip") {
      if (value != "0") fail_input(path, line, "line skip is not supported");
    } else {
      log::verbose(at(path, line, "ignoring NRRD field '" + field + "'"));
    }
  }
  for (const char* required : {"type", "dimension", "sizes", "encoding"})
    if (!seen.count(required)) fail_input(path, std::string("missing NRRD field '") + required + "'");
  if (h.type != ValueType::UInt8 && !seen.count("endian"))
    fail_input(path, "missing NRRD field 'endian' (required for " + to_string(h.type) + " data)");
  if (h.data_at_end && h.encoding != "raw") fail_input(path, "byte skip: -1 needs raw encoding");
  if (h.data_path.empty()) {
    // Attached data begins right after the blank line that ends the header.
    if (!blank_line) fail_input(path, "no data: the header names no data file and has no blank line before data");
    const auto offset = in.tellg();
    h.data_path = path;
    h.data_offset += offset < 0 ? 0 : std::uint64_t(offset);
  }
  return h;
}

}  // namespace volperf::volume::detail
