#pragma once
// Predicting larger volumes from smaller ones, measured (issue 33): every workload is held out and predicted
// by the model fitted only on workloads at most 1/r of its size, for several r, so the error of a prediction
// beyond the sizes collected is known as a function of how far beyond it goes (the ratio of the held-out
// workload's bytes to the largest training workload's). On a size ladder (collect --ladder) that is the
// error `plan` states for a volume larger than any collected: a measurement, not a rule.
#include <cmath>
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "model/validate.hpp"

namespace volperf::model {

struct ExtrapolationError {
  std::size_t row = 0;  // the held-out row (Dataset::rows)
  double ratio = 1;     // its workload's bytes / the largest training workload's (> 1)
  double cap = 1;       // the fit's r: trained on workloads of at most bytes / r
  double measured_ms = 0, predicted_ms = missing, rel_error = missing;
  // The 80 % interval from the fit's own inner leave-one-volume-out errors (no larger volume in them).
  double low_ms = missing, high_ms = missing;

  bool has_interval() const { return std::isfinite(low_ms); }
  bool inside_interval() const { return has_interval() && measured_ms >= low_ms && measured_ms <= high_ms; }
  double log_error() const { return std::log(measured_ms / predicted_ms); }  // > 0: predicted too fast
};

// The figures of the errors whose ratio lies in (low, high].
struct ExtrapolationSummary {
  double low = 1, high = 1;
  std::size_t errors = 0, with_interval = 0;
  double median_rel_error = missing;
  double median_log_error = missing;  // the bias: log(measured / predicted), > 0 when predicted too fast
  double coverage_80 = missing;       // share inside the fit's 80 % interval
};

struct ExtrapolationValidation {
  std::string model;
  std::vector<ExtrapolationError> errors;  // predicted rows only
  std::size_t fits = 0;
  double fit_ms = 0;  // wall time of all fits
};

// The ratios of the default validation: a fit on every smaller workload, and on those at most 1/8, 1/64,
// 1/512 and 1/4096 of the held-out one's bytes (the ladder's rungs are 8x apart in bytes).
std::vector<double> default_extrapolation_caps();

// For every workload with bytes and every cap r: the model fitted (UnseenVolume) on the rows of the other
// workloads of at most bytes / r bytes, when there are at least two of them, predicting the held-out
// workload's rows. The same cap twice (no workload between) is fitted once. Fits run on every core.
ExtrapolationValidation leave_larger_out(const ModelFactory& make, const Dataset& data,
                                         const std::vector<double>& caps = default_extrapolation_caps());
ExtrapolationValidation leave_larger_out(const std::string& model, const Dataset& data,
                                         const std::vector<double>& caps = default_extrapolation_caps());

// Leave the largest out: one fit on every workload of at most `max_bytes`, predicting every larger one
// (its ratio: bytes / the largest training workload's; cap: 0). Empty when fewer than two workloads are at
// most `max_bytes`.
ExtrapolationValidation fit_below(const std::string& model, const Dataset& data, double max_bytes);

// Every ratio is above 1 (the training workloads are strictly smaller): the defaults take all errors.
ExtrapolationSummary summarize(const std::vector<ExtrapolationError>& errors, double low = 1, double high = INFINITY);

// The indices of the `ratios` within a factor `width` of `ratio` (in log space), nearest first; empty when none
// comes within `width` of it (the validation does not reach that far).
std::vector<std::size_t> near_ratios(const std::vector<double>& ratios, double ratio, double width);

// The held-out log(measured / predicted) of every error whose ratio lies within a factor `width` of `ratio`,
// nearest ratios first (near_ratios).
std::vector<double> log_errors_near(const ExtrapolationValidation& v, double ratio, double width);

}  // namespace volperf::model
