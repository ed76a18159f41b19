#pragma once
// Split frames measured (`collect --split N`, schema 13) against the planner's prediction of them: per device,
// volume and N the measured slowest part and imbalance beside what the work model predicts from each part's
// counted work, fitted on the device's other volumes only (leave one volume out, as an unseen-volume
// answer). The report shows them; `plan --gpus` widens its split intervals by their errors.
#include <map>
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
  // The prediction with the split calibration of the device's other volumes (leave one volume out; see
  // calibrated_split_log_errors); missing with too few of them.
  double calibrated_slowest_ms = model::missing;
};

// One check per (device, volume, parts) of `splits` (store::split_results); `data` the collected dataset they are
// predicted from, calibrated as calibrated_split_log_errors says. `note` says which groups could not be predicted.
std::vector<SplitCheck> split_checks(const std::vector<store::SplitResult>& splits, const model::Dataset& data,
                                     std::string& note);

// log(measured / predicted) of the slowest part, sorted, over the checks that have both.
std::vector<double> split_log_errors(const std::vector<SplitCheck>& checks);

// Fewest (volume, N) groups of a device for a split calibration.
inline constexpr std::size_t min_calibration_groups = 3;

// The split calibration, per device (SplitCheck::device) with at least min_calibration_groups checks that have
// both times: exp(median log(measured / predicted)) of the slowest part over them, all N pooled. Parts are
// predicted from whole-frame fits, and on PoCL measured parts ran 1.1-1.4x that prediction
// (docs/measurements.md, "Sort-last split prediction") for a reason the work model does not see.
std::map<std::string, double> split_calibration(const std::vector<SplitCheck>& checks);

// Sets each check's calibrated_slowest_ms: its prediction times exp(median log(measured / predicted)) of its
// device's checks of the other volumes only (leave one volume out; missing with fewer than
// min_calibration_groups - 1 of them). split_checks does this.
void calibrate_leaving_volume_out(std::vector<SplitCheck>& checks);

// log(measured / calibrated) of the slowest part, sorted, over the checks calibrated: the errors a
// calibrated answer makes.
std::vector<double> calibrated_split_log_errors(const std::vector<SplitCheck>& checks);

}  // namespace volperf::plan
