#pragma once
// A measured or derived value in --json output: the number, or null where it is NaN or infinite (JSON has
// no such numbers, and a missing figure must not read as zero).
#include <cmath>
#include <nlohmann/json.hpp>

namespace volperf {

inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace volperf
