#pragma once
// The summary's split-frame section (`collect --split N`, schema 13): per device, volume and N the measured
// slowest part and imbalance beside what the work model predicts from each part's counted work, fitted on
// the device's other volumes only (leave one volume out, as the planner's unseen-volume answer). The
// measured compositing time is shown, not predicted: collect composites in host memory, the planner's
// compositing term models a GPU link.
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "store/database.hpp"

namespace volperf::report {

struct SplitCheck {
  std::string device, volume;
  int parts = 0, configs = 0;  // configurations averaged over
  double measured_slowest_ms = model::missing, predicted_slowest_ms = model::missing;
  double measured_imbalance = model::missing, predicted_imbalance = model::missing;
  double composite_ms = model::missing, unsplit_ms = model::missing;  // means over the configurations
};

// Empty when the database has no split rows; `note` says why a group could not be predicted.
std::vector<SplitCheck> split_checks(const store::Database& db, const model::Dataset& data, std::string& note);

}  // namespace volperf::report
