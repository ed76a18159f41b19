#include "core/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace volperf::stats {

double median(std::vector<double> v) {
  if (v.empty()) throw std::invalid_argument("median of no values");
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2) return v[mid];
  const double upper = v[mid];
  const double lower = *std::max_element(v.begin(), v.begin() + mid);
  return 0.5 * (lower + upper);
}

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = q * double(sorted.size() - 1);
  const std::size_t lo = std::size_t(std::floor(h)), hi = std::min(sorted.size() - 1, lo + 1);
  return sorted[lo] + (h - double(lo)) * (sorted[hi] - sorted[lo]);
}

std::pair<double, double> conformal_band(const std::vector<double>& sorted, double coverage) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (sorted.empty()) return {nan, nan};
  const double n = double(sorted.size()), tail = (1 - coverage) / 2;
  // 1-based ranks; the small epsilon keeps (n + 1) t = 2 from landing at 1.9999... by rounding.
  const double k = std::floor((n + 1) * tail + 1e-9), m = std::ceil((n + 1) * (1 - tail) - 1e-9);
  const std::size_t lo = std::size_t(std::clamp(k, 1.0, n)) - 1, hi = std::size_t(std::clamp(m, 1.0, n)) - 1;
  return {sorted[lo], sorted[hi]};
}

double mad(const std::vector<double>& v, double med) {
  std::vector<double> dev(v.size());
  std::transform(v.begin(), v.end(), dev.begin(), [med](double x) { return std::fabs(x - med); });
  return median(std::move(dev));
}

Summary summarize(const std::vector<double>& v) {
  Summary s;
  if (v.empty()) return s;
  s.n = v.size();
  s.median = median(v);
  s.mad = mad(v, s.median);
  auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  s.min = *lo;
  s.max = *hi;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(s.n);
  double sq = 0;
  for (double x : v) sq += (x - s.mean) * (x - s.mean);
  const double sd = s.n > 1 ? std::sqrt(sq / double(s.n - 1)) : 0.0;
  s.cv = s.mean != 0 ? sd / std::fabs(s.mean) : 0.0;
  return s;
}

std::vector<bool> outliers(const std::vector<double>& v, double k) {
  std::vector<bool> flags(v.size(), false);
  if (v.size() < 3) return flags;
  const double med = median(v);
  const double scale = 1.4826 * mad(v, med);
  if (scale == 0) return flags;
  for (std::size_t i = 0; i < v.size(); ++i) flags[i] = std::fabs(v[i] - med) > k * scale;
  return flags;
}

double r_squared(const std::vector<double>& measured, const std::vector<double>& predicted) {
  if (measured.empty()) return std::numeric_limits<double>::quiet_NaN();
  double mean = 0;
  for (double v : measured) mean += v;
  mean /= double(measured.size());
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    ss_res += (measured[i] - predicted[i]) * (measured[i] - predicted[i]);
    ss_tot += (measured[i] - mean) * (measured[i] - mean);
  }
  return ss_tot > 0 ? 1.0 - ss_res / ss_tot : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace volperf::stats
