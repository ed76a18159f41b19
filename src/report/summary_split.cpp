// The summary's split-frame table (plan/split_check.hpp computes what it shows).
#include <cmath>

#include "report/report.hpp"
#include "report/summary_tables.hpp"

namespace volperf::report {
namespace {

std::string cell_ms(double v) { return std::isfinite(v) ? fixed(v, v >= 100 ? 1 : v >= 1 ? 3 : 4) : "-"; }
std::string cell_ratio(double v) { return std::isfinite(v) ? fixed(v, 2) : "-"; }
std::string cell_error(double predicted, double measured) {
  if (!std::isfinite(predicted) || !(measured > 0)) return "-";
  return fixed(100 * std::abs(predicted - measured) / measured, 1) + " %";
}

}  // namespace

TextTable split_table(const Summary& s) {
  TextTable t{{"device", "volume", "parts", "configurations", "unsplit ms", "slowest part ms", "predicted",
               "error", "imbalance", "predicted", "compositing ms (host)"},
              {},
              {false, false, true, true, true, true, true, true, true, true, true}};
  for (const auto& c : s.splits)
    t.rows.push_back({c.device, c.volume, std::to_string(c.parts), std::to_string(c.configs), cell_ms(c.unsplit_ms),
                      cell_ms(c.measured_slowest_ms), cell_ms(c.predicted_slowest_ms),
                      cell_error(c.predicted_slowest_ms, c.measured_slowest_ms), cell_ratio(c.measured_imbalance),
                      cell_ratio(c.predicted_imbalance), cell_ms(c.composite_ms)});
  return t;
}

std::string split_guide() {
  return "Each configuration collected with --split N was also rendered as N kd parts, one after another on the "
         "same device. Slowest part and imbalance (slowest / mean part) are means over the configurations; the "
         "prediction is the work model's from each part's counted work, fitted without the volume (unseen "
         "volume). Compositing ran in host memory and is not what the planner's interconnect term models.";
}

}  // namespace volperf::report
