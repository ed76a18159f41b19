#pragma once
// The error distribution behind a plan's intervals and confidences: held-out log(measured / predicted)
// of a cross-validation, used as it came out (empirical quantiles, no normal assumption), so a model
// that is badly wrong for a fifth of the GPUs says so in its interval.
#include <string>
#include <vector>

#include "model/predictor.hpp"

namespace volperf::plan {

// At most `n` evenly spaced quantiles, (i + 0.5) / n, of a sorted vector (the vector itself when it is short
// enough): how combine keeps large bands fast, and what plan --workload sums over to match it exactly.
std::vector<double> thinned(const std::vector<double>& sorted, std::size_t n);
inline constexpr std::size_t combine_points = 200;  // per band in combine

class ErrorBand {
 public:
  ErrorBand() = default;
  // Non-finite values are dropped; the rest are sorted.
  explicit ErrorBand(std::vector<double> log_errors);

  bool empty() const { return log_errors_.empty(); }
  std::size_t size() const { return log_errors_.size(); }
  const std::vector<double>& log_errors() const { return log_errors_; }

  // Central interval holding `coverage` of the errors around a prediction (low, high in ms).
  model::Interval interval(double predicted_ms, double coverage) const;
  // Share of errors under which the measured time would stay within the budget: P(t <= budget).
  double probability_within(double predicted_ms, double budget_ms) const;
  // Median relative error |p - m| / m the errors imply.
  double median_relative_error() const;

  // Two independent error sources one after the other (a size fit, then a GPU scaling): every sum of
  // one error of each. Inputs are first thinned to combine_points evenly spaced quantiles to stay fast.
  static ErrorBand combine(const ErrorBand& first, const ErrorBand& second);

 private:
  std::vector<double> log_errors_;
};

}  // namespace volperf::plan
