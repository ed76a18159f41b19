#include "cli/numbers.hpp"

#include <cmath>
#include <exception>
#include <sstream>

#include "core/error.hpp"

namespace volperf::cli {

std::vector<double> parse_numbers(const std::string& text, char separator, const std::string& option) {
  std::vector<double> out;
  std::stringstream s(text);
  for (std::string cell; std::getline(s, cell, separator);) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(cell, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != cell.size() || !std::isfinite(v)) fail_usage(option + ": '" + text + "' is not a list of numbers");
    out.push_back(v);
  }
  return out;
}

std::array<double, 2> parse_rotation(const std::string& text) {
  const auto rot = parse_numbers(text, ',', "--rotate");
  if (rot.size() != 2) fail_usage("--rotate: expected X,Y degrees, got '" + text + "'");
  return {rot[0], rot[1]};
}

}  // namespace volperf::cli
