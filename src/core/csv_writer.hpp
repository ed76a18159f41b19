#pragma once
// RFC 4180 output: fields with a comma, quote or line break are quoted, quotes doubled.
#include <string>
#include <vector>

namespace volperf::csv {

std::string quote(const std::string& field);
std::string line(const std::vector<std::string>& fields);  // with trailing "\n"

}  // namespace volperf::csv
