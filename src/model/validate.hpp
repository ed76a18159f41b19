#pragma once
// Outer cross-validation of a model (leave one GPU out, leave one workload out), its summary figures,
// and the feature ablation of the thesis's Tables 4.7 and 4.8.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "model/model.hpp"

namespace volperf::model {

struct HeldOutPrediction {
  std::size_t row = 0;  // index into Dataset::rows
  double measured_ms = 0, predicted_ms = missing, rel_error = missing;  // NaN where the model cannot predict
};

struct FoldInfo {
  std::string held_out;               // device or workload name
  std::vector<std::string> kept;      // features the inner cross-validation kept
  double train_r2 = missing;
  double test_r2 = missing;           // R^2 of this fold's predictions (ms), as the thesis scores a volume
  double median_rel_error = missing;
  double fit_ms = 0;
};

struct Summary {
  std::string model;
  Scheme scheme = Scheme::Logo;
  bool applicable = true;             // the model's form can predict under this scheme at all
  std::size_t rows = 0, predicted = 0;
  double median_rel_error = missing, mean_rel_error = missing;
  double r2 = missing, r2_log = missing;  // over predicted rows, in ms and in log ms
  double fit_ms = 0;                      // wall time of all fits and predictions of the cross-validation
  std::map<std::string, double> median_by_vendor;
};

struct Validation {
  Summary summary;
  std::vector<HeldOutPrediction> predictions;
  std::vector<FoldInfo> folds;
};

using ModelFactory = std::function<std::unique_ptr<Model>()>;

Validation cross_validate(const ModelFactory& make, const Dataset& data, Scheme scheme);
Validation cross_validate(const std::string& model, const Dataset& data, Scheme scheme);

struct AblationRow {
  std::string label;                  // e.g. "bw, cores, log_size"
  std::vector<std::string> features;
  bool log_time = false;
  double train_r2 = missing, test_r2 = missing;  // medians over folds
  double median_rel_error = missing;
  std::vector<FoldInfo> folds;
};

// Lovo: the unseen-volume model's volume and device feature choices (Tables 4.7, 4.8) in linear and log
// time; Logo: the unseen-GPU model's device feature choices. Choices whose features the data lack
// (e.g. resolution and fill for imported kernels) are left out.
std::vector<AblationRow> ablation(const Dataset& data, Scheme scheme);

}  // namespace volperf::model
