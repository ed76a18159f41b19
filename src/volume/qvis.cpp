// QVis .dat descriptors ("Key: value" lines) as written by the thesis's renderer and the Open SciVis
// collection: ObjectFileName, Resolution, SliceThickness, Format, and an optional Endianness.
#include <fstream>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/util.hpp"
#include "volume/header_parsing.hpp"

namespace volperf::volume::detail {

namespace {

// Keys other QVis writers emit that say nothing volperf needs.
const std::set<std::string> ignored_keys = {"taggedfilename", "objecttype", "objectmodel", "gridtype",
                                            "nbrtags", "objectindices", "channels"};

ValueType parse_format(const std::string& file, long line, const std::string& value) {
  const std::string v = util::to_lower(value);
  if (v == "uchar") return ValueType::UInt8;
  if (v == "ushort") return ValueType::UInt16;
  if (v == "float") return ValueType::Float32;
  fail_input(file, line, "unknown Format '" + value + "'; expected UCHAR, USHORT or FLOAT");
}

bool parse_endianness(const std::string& file, long line, const std::string& value) {
  const std::string v = util::to_lower(value);
  if (v == "little" || v == "little_endian") return false;
  if (v == "big" || v == "big_endian") return true;
  fail_input(file, line, "unknown Endianness '" + value + "'; expected LITTLE or BIG");
}

}  // namespace

Header parse_qvis(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail_input(path, "cannot read");
  Header h;
  h.format = "qvis";
  h.header_path = path;
  std::map<std::string, long> seen;
  std::string text;
  for (long line = 1; std::getline(in, text); ++line) {
    const std::string trimmed = util::trim(text);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const auto colon = trimmed.find(':');
    if (colon == std::string::npos) fail_input(path, line, "expected 'Key: value', found '" + trimmed + "'");
    const std::string key = util::to_lower(util::trim(trimmed.substr(0, colon)));
    const std::string value = util::trim(trimmed.substr(colon + 1));
    if (!seen.emplace(key, line).second)
      fail_input(path, line, "duplicate " + util::trim(trimmed.substr(0, colon)) + " (first on line " +
                                 std::to_string(seen[key]) + ")");
    if (key == "objectfilename") {
      if (value.empty()) fail_input(path, line, "empty ObjectFileName");
      h.data_path = resolve_beside(path, value);
    } else if (key == "resolution") {
      h.dims = parse_dims(path, line, "Resolution", value);
    } else if (key == "slicethickness") {
      h.spacing = parse_spacing(path, line, "SliceThickness", value);
    } else if (key == "format") {
      h.type = parse_format(path, line, value);
    } else if (key == "endianness" || key == "byteorder") {
      h.big_endian = parse_endianness(path, line, value);
    } else if (!ignored_keys.count(key)) {
      log::verbose(at(path, line, "ignoring unknown QVis key '" + key + "'"));
    }
  }
  for (const char* required : {"ObjectFileName", "Resolution", "Format"})
    if (!seen.count(util::to_lower(required))) fail_input(path, std::string("missing ") + required);
  return h;
}

}  // namespace volperf::volume::detail
