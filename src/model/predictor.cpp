#include "model/predictor.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/stats.hpp"

namespace volperf::model {

Predictor Predictor::train(const std::string& name, const Dataset& data, Scheme scheme) {
  Predictor p;
  p.name_ = name;
  p.model_ = make_model(name);
  if (!p.model_->handles(scheme))
    throw std::invalid_argument("model '" + name + "' cannot answer the " + to_string(scheme) + " question");
  std::vector<std::size_t> all(data.rows.size());
  std::iota(all.begin(), all.end(), 0);
  p.model_->fit(data, all, {scheme});
  const Validation v = cross_validate(name, data, scheme);
  p.summary_ = v.summary;
  for (const auto& h : v.predictions) {
    if (!(h.predicted_ms > 0)) continue;
    p.log_errors_.push_back(std::log(h.measured_ms / h.predicted_ms));
    p.relative_errors_.push_back(h.rel_error);
  }
  std::sort(p.log_errors_.begin(), p.log_errors_.end());
  std::sort(p.relative_errors_.begin(), p.relative_errors_.end());
  return p;
}

Interval interval_from_log_errors(const std::vector<double>& sorted_log_errors, double predicted_ms, double coverage) {
  Interval i;
  i.coverage = coverage;
  if (!(predicted_ms > 0) || sorted_log_errors.empty()) return i;
  const auto [lo, hi] = stats::conformal_band(sorted_log_errors, coverage);
  i.low_ms = predicted_ms * std::exp(lo);
  i.high_ms = predicted_ms * std::exp(hi);
  return i;
}

Interval Predictor::interval(double predicted_ms, double coverage) const {
  return interval_from_log_errors(log_errors_, predicted_ms, coverage);
}

}  // namespace volperf::model
