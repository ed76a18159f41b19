#pragma once
// What the procurement planner calls: a named model fitted on a dataset, predictions for pairs that
// are not in the data (a catalog GPU, a volume not yet rendered), and the model's cross-validated
// error distribution for prediction intervals.
//
//   auto p = model::Predictor::train("nearest-gpu", data, model::Scheme::UnseenGpu);
//   model::Device gpu{.name = "RX 7900 XT", .vendor = "AMD", .vendor_bandwidth_gbs = 800, ...};
//   double ms = p.predict_ms(gpu, data.workloads[w]);
//   auto band = p.interval(ms, 0.8);  // 80 % of held-out errors fell inside
#include <memory>
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "model/model.hpp"
#include "model/validate.hpp"

namespace volperf::model {

struct Interval {
  double low_ms = missing, high_ms = missing;
  double coverage = 0;  // the fraction of cross-validated errors the interval's ratios were taken from
};

// Interval of `coverage` around a prediction from sorted held-out log(measured / predicted): the
// prediction times exp of the errors' conformal band (stats::conformal_band: the order statistics that hold
// a new error with at least that probability), no normal assumption. Missing bounds without errors or without a positive prediction. Predictor and the
// planner's ErrorBand both answer with it.
Interval interval_from_log_errors(const std::vector<double>& sorted_log_errors, double predicted_ms, double coverage);

class Predictor {
 public:
  // Fits `model` on all rows and cross-validates it under `error_scheme` (the question the planner
  // asks: an unseen GPU is UnseenGpu, an unseen volume UnseenVolume). Throws std::invalid_argument for unknown
  // models or a scheme the model cannot answer.
  static Predictor train(const std::string& model, const Dataset& data, Scheme error_scheme = Scheme::UnseenGpu);

  const std::string& model_name() const { return name_; }
  std::vector<std::string> kept_features() const { return model_->kept_features(); }
  // NaN when the model cannot predict this pair (see Model::predict_ms).
  double predict_ms(const Device& device, const Workload& workload) const { return model_->predict_ms(device, workload); }

  // Held-out log(measured / predicted) of the cross-validation, sorted: the error distribution.
  const std::vector<double>& log_errors() const { return log_errors_; }
  // Held-out relative errors |p - m| / m, sorted.
  const std::vector<double>& relative_errors() const { return relative_errors_; }
  const Summary& validation() const { return summary_; }
  // Central interval of `coverage` for a prediction, from the empirical quantiles of log_errors().
  Interval interval(double predicted_ms, double coverage = 0.8) const;

 private:
  std::string name_;
  std::shared_ptr<Model> model_;
  std::vector<double> log_errors_, relative_errors_;
  Summary summary_;
};

}  // namespace volperf::model
