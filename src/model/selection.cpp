#include "model/selection.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "core/stats.hpp"

namespace volperf::model {

double median_relative_error(const std::vector<double>& predicted, const std::vector<double>& measured) {
  if (predicted.empty()) return std::numeric_limits<double>::infinity();
  std::vector<double> errors(predicted.size());
  for (std::size_t i = 0; i < predicted.size(); ++i) errors[i] = relative_error(predicted[i], measured[i]);
  return stats::median(std::move(errors));
}

double rms_log_error(const std::vector<double>& predicted, const std::vector<double>& measured) {
  if (predicted.empty()) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    if (!(predicted[i] > 0) || !std::isfinite(predicted[i])) return std::numeric_limits<double>::infinity();
    const double e = std::log(measured[i] / predicted[i]);
    sum += e * e;
  }
  return std::sqrt(sum / double(predicted.size()));
}

std::vector<double> log_errors(const std::vector<double>& predicted, const std::vector<double>& measured) {
  std::vector<double> out;
  for (std::size_t i = 0; i < predicted.size(); ++i)
    if (predicted[i] > 0 && std::isfinite(predicted[i])) out.push_back(std::log(measured[i] / predicted[i]));
  return out;
}

int architecture_group(const Dataset& data, int device) {
  const std::string& arch = data.devices[std::size_t(device)].architecture;
  if (arch.empty()) return device;
  for (int d = 0; d < device; ++d)
    if (data.devices[std::size_t(d)].architecture == arch) return d;
  return device;
}

int group_of(const Dataset& data, std::size_t row, const FitContext& context) {
  const auto& o = data.rows[row];
  switch (context.selection) {
    case Scheme::UnseenGpu: return context.by_architecture ? architecture_group(data, o.device) : o.device;
    case Scheme::UnseenVolume: return o.workload;
    case Scheme::Transfer:
      return data.devices[std::size_t(o.device)].device_type == context.to_type ? o.workload : -1;
  }
  return o.device;
}

ForwardPath forward_path(std::size_t candidates, double start_score, std::size_t max_added,
                         const std::function<double(const std::vector<std::size_t>&)>& score,
                         const std::function<bool(const std::vector<std::size_t>&, std::size_t)>& allowed,
                         double min_gain, double tie_tolerance, std::size_t first) {
  ForwardPath path;
  path.score = start_score;
  std::vector<double> scores(candidates);
  std::vector<char> scored(candidates);
  while (path.chosen.size() < max_added) {
    // Every admitted candidate scored (from `first` on, round the end), then picked in index order.
    for (std::size_t k = 0; k < candidates; ++k) {
      const std::size_t i = (first + k) % candidates;
      scored[i] = std::find(path.chosen.begin(), path.chosen.end(), i) == path.chosen.end() && allowed(path.chosen, i);
      if (!scored[i]) continue;
      auto trial = path.chosen;
      trial.push_back(i);
      scores[i] = score(trial);
    }
    double round_score = std::numeric_limits<double>::infinity();
    std::size_t pick = candidates;
    for (std::size_t i = 0; i < candidates; ++i) {
      if (!scored[i]) continue;
      const double s = scores[i];
      if (pick == candidates ? s < round_score : s < round_score - tie_tolerance * std::fabs(round_score))
        round_score = s, pick = i;
    }
    if (pick == candidates || !(round_score < path.score - min_gain)) break;
    path.chosen.push_back(pick);
    path.scores.push_back(round_score);
    path.score = round_score;
  }
  return path;
}

Selection forward_select(const std::vector<std::string>& mandatory, const std::vector<std::string>& candidates,
                         const std::function<double(const std::vector<std::string>&)>& score,
                         std::size_t max_features, double min_gain, std::size_t first) {
  auto names = [&](const std::vector<std::size_t>& chosen) {
    std::vector<std::string> features = mandatory;
    for (std::size_t i : chosen) features.push_back(candidates[i]);
    return features;
  };
  // Scores equal to within rounding are ties, won by the earlier candidate: two feature sets with one
  // column span (log_cores_clock + log_cores vs + log_clock) score alike up to the last bits, which a rank
  // update and a refit round differently.
  const ForwardPath path = forward_path(
      candidates.size(), score(mandatory), max_features > mandatory.size() ? max_features - mandatory.size() : 0,
      [&](const std::vector<std::size_t>& chosen) { return score(names(chosen)); },
      [](const std::vector<std::size_t>&, std::size_t) { return true; }, min_gain, 1e-9, first);
  return {names(path.chosen), path.score};
}

std::size_t first_candidate(const FitContext& context, std::size_t candidates) {
  return context.outer_group < 0 ? 0 : std::size_t(context.outer_group % 2) * (candidates / 2);
}

}  // namespace volperf::model
