#pragma once
// Split frames measured (`collect --split N`, schema 13) against the planner's prediction of them: per device,
// volume and N the measured slowest part and imbalance beside what the work model predicts from each part's
// counted work, fitted on the device's other volumes only (leave one volume out, as an unseen-volume
// answer). The report shows them; `plan --gpus` widens its split intervals by their errors.
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "store/splits.hpp"

namespace volperf::plan {

struct SplitCheck {
  std::string device, volume;
  int parts = 0, configs = 0;  // configurations measured
  // Configurations predicted (their frame's work is known). When any is, the measured means are over those
  // same configurations, so measured and predicted compare like with like.
  int predicted_configs = 0;
  double measured_slowest_ms = model::missing, predicted_slowest_ms = model::missing;
  double measured_imbalance = model::missing, predicted_imbalance = model::missing;
  double composite_ms = model::missing, unsplit_ms = model::missing;  // means over the configurations
};

// One check per (device, volume, parts) of `splits` (store::split_results); `data` the collected dataset they are
// predicted from. `note` says which groups could not be predicted.
std::vector<SplitCheck> split_checks(const std::vector<store::SplitResult>& splits, const model::Dataset& data,
                                     std::string& note);

// log(measured / predicted) of the slowest part, sorted, over the checks that have both.
std::vector<double> split_log_errors(const std::vector<SplitCheck>& checks);

}  // namespace volperf::plan
