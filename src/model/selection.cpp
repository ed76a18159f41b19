#include "model/selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/stats.hpp"

namespace volperf::model {

double relative_error(double predicted, double measured) {
  if (!std::isfinite(predicted)) return std::numeric_limits<double>::infinity();
  return std::fabs(predicted - measured) / measured;
}

double median_relative_error(const std::vector<double>& predicted, const std::vector<double>& measured) {
  if (predicted.empty()) return std::numeric_limits<double>::infinity();
  std::vector<double> errors(predicted.size());
  for (std::size_t i = 0; i < predicted.size(); ++i) errors[i] = relative_error(predicted[i], measured[i]);
  return stats::median(std::move(errors));
}

std::vector<double> log_errors(const std::vector<double>& predicted, const std::vector<double>& measured) {
  std::vector<double> out;
  for (std::size_t i = 0; i < predicted.size(); ++i)
    if (predicted[i] > 0 && std::isfinite(predicted[i])) out.push_back(std::log(measured[i] / predicted[i]));
  return out;
}

int group_of(const Dataset& data, std::size_t row, const FitContext& context) {
  const auto& o = data.rows[row];
  switch (context.selection) {
    case Scheme::Logo: return o.device;
    case Scheme::Lovo: return o.workload;
    case Scheme::Transfer:
      return data.devices[std::size_t(o.device)].device_type == context.to_type ? o.workload : -1;
  }
  return o.device;
}

Selection forward_select(const std::vector<std::string>& mandatory, const std::vector<std::string>& candidates,
                         const std::function<double(const std::vector<std::string>&)>& score,
                         std::size_t max_features, double min_gain) {
  Selection best{mandatory, score(mandatory)};
  std::vector<std::string> pool = candidates;
  while (best.features.size() < max_features && !pool.empty()) {
    double round_score = std::numeric_limits<double>::infinity();
    std::size_t pick = pool.size();
    for (std::size_t i = 0; i < pool.size(); ++i) {
      auto trial = best.features;
      trial.push_back(pool[i]);
      const double s = score(trial);
      // Scores equal to within rounding are ties, won by the earlier candidate: two feature sets with
      // one column span (log_cores_clock + log_cores vs + log_clock) score alike up to the last bits,
      // which a rank update and a refit round differently.
      if (pick == pool.size() ? s < round_score : s < round_score - 1e-9 * std::fabs(round_score))
        round_score = s, pick = i;
    }
    if (pick == pool.size() || !(round_score < best.score - min_gain)) break;
    best.features.push_back(pool[pick]);
    best.score = round_score;
    pool.erase(pool.begin() + std::ptrdiff_t(pick));
  }
  return best;
}

}  // namespace volperf::model
