#include "plan/error_band.hpp"

#include <algorithm>
#include <cmath>

#include "core/stats.hpp"

namespace volperf::plan {
std::vector<double> thinned(const std::vector<double>& sorted, std::size_t n) {
  if (sorted.size() <= n) return sorted;
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = stats::quantile(sorted, (double(i) + 0.5) / double(n));
  return out;
}

ErrorBand::ErrorBand(std::vector<double> log_errors) {
  for (double e : log_errors)
    if (std::isfinite(e)) log_errors_.push_back(e);
  std::sort(log_errors_.begin(), log_errors_.end());
}

model::Interval ErrorBand::interval(double predicted_ms, double coverage) const {
  return model::interval_from_log_errors(log_errors_, predicted_ms, coverage);
}

double ErrorBand::probability_within(double predicted_ms, double budget_ms) const {
  if (empty() || !(predicted_ms > 0) || !(budget_ms > 0)) return model::missing;
  // measured = predicted x exp(e) <= budget  <=>  e <= log(budget / predicted)
  const double limit = std::log(budget_ms / predicted_ms);
  const auto n = std::upper_bound(log_errors_.begin(), log_errors_.end(), limit) - log_errors_.begin();
  return double(n) / double(log_errors_.size());
}

double ErrorBand::median_relative_error() const {
  if (empty()) return model::missing;
  std::vector<double> rel;
  // measured = p e^x: |p - m| / m = |e^-x - 1|
  for (double e : log_errors_) rel.push_back(std::fabs(std::exp(-e) - 1));
  return stats::median(std::move(rel));
}

ErrorBand ErrorBand::combine(const ErrorBand& first, const ErrorBand& second) {
  if (first.empty()) return second;
  if (second.empty()) return first;
  const auto a = thinned(first.log_errors_, combine_points), b = thinned(second.log_errors_, combine_points);
  std::vector<double> sums;
  sums.reserve(a.size() * b.size());
  for (double x : a)
    for (double y : b) sums.push_back(x + y);
  return ErrorBand(std::move(sums));
}

}  // namespace volperf::plan
