#pragma once
// `volperf report extrapolation`: how well the volume step predicts volumes larger than any it was fitted on
// (model/extrapolation.hpp), by how far it extrapolates, and the leave-the-largest-out split of issue 33
// (fitted on the volumes up to a size, predicting every larger one). Markdown and JSON; build() fits, the
// writers only format.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/dataset.hpp"
#include "model/extrapolation.hpp"

namespace volperf::report {

struct ExtrapolationBin {
  double low = 1, high = 1;  // size ratios (low, high]
  std::size_t errors = 0, with_interval = 0;
  double median_rel_error = model::missing;
  double median_log_error = model::missing;  // the bias: log(measured / predicted), > 0 when predicted too fast
  double coverage_80 = model::missing;       // share inside the fit's 80 % interval
};

struct ExtrapolationReport {
  std::string database, model, generated_at, tool_version;
  const model::Dataset* data = nullptr;
  model::ExtrapolationValidation validation;  // every workload from smaller ones, every cap
  std::vector<ExtrapolationBin> bins;         // by ratio
  double train_max_bytes = 0;
  model::ExtrapolationValidation largest;     // the leave-the-largest-out fit
  ExtrapolationBin largest_summary;
};

// Throws Error(Usage) for a model that cannot predict an unseen volume.
ExtrapolationReport build_extrapolation(const model::Dataset& data, const std::string& model, double train_max_bytes);

// The bins' figures over a list of errors (ratio bins (1, 2], (2, 8], (8, 64], (64, 512], (512, inf)).
ExtrapolationBin summarize(const std::vector<model::ExtrapolationError>& errors, double low, double high);

nlohmann::json to_json(const ExtrapolationReport& report);
std::string to_markdown(const ExtrapolationReport& report);

}  // namespace volperf::report
