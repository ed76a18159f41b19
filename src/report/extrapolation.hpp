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

struct ExtrapolationReport {
  std::string database, model, generated_at, tool_version;
  const model::Dataset* data = nullptr;
  model::ExtrapolationValidation validation;  // every workload from smaller ones, every cap
  std::vector<model::ExtrapolationSummary> bins;  // by ratio (1, 2], (2, 8], (8, 64], (64, 512], (512, inf)
  double train_max_bytes = 0;
  model::ExtrapolationValidation largest;     // the leave-the-largest-out fit
  model::ExtrapolationSummary largest_summary;
};

// Throws Error(Usage) for a model that cannot predict an unseen volume.
ExtrapolationReport build_extrapolation(const model::Dataset& data, const std::string& model, double train_max_bytes);

nlohmann::json to_json(const ExtrapolationReport& report);
std::string to_markdown(const ExtrapolationReport& report);

}  // namespace volperf::report
