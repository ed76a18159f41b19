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

// The central share of the inner folds' errors an interval holds, and the fewest inner errors that make
// one (with fewer, a 10th and 90th percentile are one or two numbers, not a distribution: no interval).
inline constexpr double interval_coverage = 0.8;
inline constexpr std::size_t min_interval_errors = 5;

struct HeldOutPrediction {
  std::size_t row = 0;  // index into Dataset::rows
  double measured_ms = 0, predicted_ms = missing, rel_error = missing;  // NaN where the model cannot predict
  // The 80 % interval: the prediction times the 10th and 90th percentile of log(measured / predicted)
  // over the inner cross-validation of this fold's training rows (never this row). NaN without one.
  double low_ms = missing, high_ms = missing;
};

struct FoldInfo {
  std::string held_out;               // device or workload name
  std::vector<std::string> kept;      // features the inner cross-validation kept
  double train_r2 = missing;
  double test_r2 = missing;           // R^2 of this fold's predictions (ms), as the thesis scores a volume
  double median_rel_error = missing;
  double fit_ms = 0;
  std::size_t inner_errors = 0;       // inner held-out errors the fold's interval was made of
};

struct Summary {
  std::string model;
  Scheme scheme = Scheme::UnseenGpu;
  bool applicable = true;             // the model's form can predict under this scheme at all
  std::size_t rows = 0, predicted = 0;
  double median_rel_error = missing, mean_rel_error = missing;
  double r2 = missing, r2_log = missing;  // over predicted rows, in ms and in log ms
  double fit_ms = 0;                      // wall time of all fits and predictions of the cross-validation
  // Share of predicted held-out measurements inside their 80 % interval (NaN when none has one).
  double coverage_80 = missing;
  std::size_t with_interval = 0;
  std::map<std::string, double> median_by_vendor;
};

struct Validation {
  Summary summary;
  std::vector<HeldOutPrediction> predictions;
  std::vector<FoldInfo> folds;
};

using ModelFactory = std::function<std::unique_ptr<Model>()>;

// Folds run on every core (deterministic: each fold's result has its own slot). `context` names the
// scheme (and for Transfer the device types); rows of other device types take no part in a Transfer.
// A progress line with an estimate goes to stderr once it runs longer than a second.
Validation cross_validate(const ModelFactory& make, const Dataset& data, const FitContext& context);
Validation cross_validate(const ModelFactory& make, const Dataset& data, Scheme scheme);
Validation cross_validate(const std::string& model, const Dataset& data, Scheme scheme);
Validation cross_validate(const std::string& model, const Dataset& data, const FitContext& context);

// The summary figures of held-out predictions (median and mean relative error, R^2, coverage, per vendor).
void summarize_predictions(const Dataset& data, const std::vector<HeldOutPrediction>& predictions, Summary& summary);

// Cross-suite transfer (report transfer --train-source A --test-source B): the model fitted once on suite A's
// source- and target-type timings and on suite B's source-type timings only (B's workloads are known from
// its CPUs, as plan knows the ray caster from the collected CPUs), then B's target-type timings predicted;
// its intervals from the inner cross-validation of that fit. B's target-type rows never enter the fit.
// Sources are Workload::source. Throws std::invalid_argument for an unknown model, equal sources, or a
// source without the timings it needs.
Validation cross_suite(const std::string& model, const Dataset& data, const std::string& train_source,
                       const std::string& test_source, const FitContext& context);

// The plain inner cross-validation a model without its own inner errors gets: the scheme's folds on the
// training rows `train`, the model refitted for each (its own selection included); log(measured /
// predicted) of every inner held-out row.
std::vector<double> plain_inner_errors(const ModelFactory& make, const Dataset& data, const std::vector<std::size_t>& train,
                                       const FitContext& context);

// R^2 of predictions against measurements (rows with a finite prediction), in ms or in log ms.
double held_out_r2(const std::vector<double>& predicted, const std::vector<double>& measured, bool logs);

// The outer folds alone: held-out predictions with their intervals, and the per-fold figures.
struct FoldRun {
  std::vector<HeldOutPrediction> predictions;
  std::vector<FoldInfo> folds;
};
FoldRun run_folds(const ModelFactory& make, const Dataset& data, const FitContext& context, bool applicable,
                  const std::string& label);
// One fold given its rows (cross_suite): fitted on `train`, `test` predicted with intervals from the fit's inner
// cross-validation; `label` names what was held out.
FoldRun run_split(const ModelFactory& make, const Dataset& data, const std::vector<std::size_t>& train,
                  const std::vector<std::size_t>& test, const FitContext& context, const std::string& label);

struct AblationRow {
  std::string label;                  // e.g. "bw, cores, log_size"
  std::vector<std::string> features;
  bool log_time = false;
  double train_r2 = missing, test_r2 = missing;  // medians over folds
  double median_rel_error = missing;
  std::vector<FoldInfo> folds;
};

// UnseenVolume: the unseen-volume model's volume and device feature choices (Tables 4.7, 4.8) in linear and log
// time; UnseenGpu: the unseen-GPU model's device feature choices. Choices whose features the data lack
// (e.g. resolution and fill for imported kernels) are left out. UnseenGpu folds come from one fit per
// workload (row-deletion identities) unless exact_refits asks for a fit per fold (the tests' reference).
std::vector<AblationRow> ablation(const Dataset& data, Scheme scheme, bool exact_refits = false);
// The cross-validations ablation() runs, and the folds of each cross-validation of this context:
// a report's units of work for its progress line.
std::size_t ablation_size(const Dataset& data, Scheme scheme);
std::size_t fold_count(const Dataset& data, const FitContext& context);

}  // namespace volperf::model
