#pragma once
// Number lists on the command line ("0,30", "0.25,0.5,1"), shared by render and volumes inspect --work.
#include <array>
#include <string>
#include <vector>

namespace volperf::cli {

// A usage error (exit 2) naming the option when a cell is not a finite number.
std::vector<double> parse_numbers(const std::string& text, char separator, const std::string& option);

// --rotate X,Y: the orbit about x, then about y, in degrees.
std::array<double, 2> parse_rotation(const std::string& text);

}  // namespace volperf::cli
