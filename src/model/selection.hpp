#pragma once
// Scoring and greedy feature selection shared by the models' inner cross-validation.
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "model/model.hpp"

namespace volperf::model {

// |predicted - measured| / measured; +inf where there is no prediction. Inline: the inner
// cross-validations take millions of them.
inline double relative_error(double predicted_ms, double measured_ms) {
  if (!std::isfinite(predicted_ms)) return std::numeric_limits<double>::infinity();
  return std::fabs(predicted_ms - measured_ms) / measured_ms;
}

// Median relative error over all rows; a row without a prediction counts as infinitely wrong, so a
// feature set cannot look good by predicting fewer rows.
double median_relative_error(const std::vector<double>& predicted_ms, const std::vector<double>& measured_ms);

// sqrt(mean(log(measured / predicted)^2)) over all rows: a relative error that, unlike the median, counts
// every row, so a selection scored by it sees the one held-out volume that is missed by 80 %. +inf where a
// row has no positive prediction.
double rms_log_error(const std::vector<double>& predicted_ms, const std::vector<double>& measured_ms);

// The cross-validation group of a row: its device (UnseenGpu; with by_architecture the architecture's first
// device, so all of an architecture's GPUs are one group), its workload (UnseenVolume), or for Transfer its
// workload when the device is of the target type and -1 (never held out, never scored) otherwise.
int group_of(const Dataset& data, std::size_t row, const FitContext& context);
// The first device of `device`'s architecture (itself when it has none): leave-one-architecture-out's group.
int architecture_group(const Dataset& data, int device);

// log(measured / predicted) of the rows with a positive prediction: an interval's raw material.
std::vector<double> log_errors(const std::vector<double>& predicted_ms, const std::vector<double>& measured_ms);

// Greedy forward selection, the one both the models' feature choice and frame's term choice use. Lower
// scores are better. Each round scores every candidate that `allowed` admits next to those chosen so far
// and adds the lowest, while it is below the current score by more than min_gain and fewer than
// max_added were added. Within a round a score that is lower by no more than tie_tolerance (relative)
// does not displace an earlier candidate. The candidates of a round are scored starting at `first`
// (round the end) and then compared in index order, so the path does not depend on it: folds that
// select side by side start at different candidates and build their shared fits (FoldMemo) in
// parallel instead of waiting for each other.
struct ForwardPath {
  std::vector<std::size_t> chosen;  // candidate indices, in the order added
  std::vector<double> scores;       // the score after each addition
  double score = 0;                 // the last of scores, or start_score when nothing was added
};
ForwardPath forward_path(std::size_t candidates, double start_score, std::size_t max_added,
                         const std::function<double(const std::vector<std::size_t>&)>& score,
                         const std::function<bool(const std::vector<std::size_t>&, std::size_t)>& allowed,
                         double min_gain, double tie_tolerance = 0, std::size_t first = 0);

struct Selection {
  std::vector<std::string> features;
  double score = 0;  // the inner-CV median relative error of that choice
};

// Forward selection: from `mandatory`, repeatedly add the candidate that lowers the score most, and
// stop when no candidate lowers it by at least min_gain (absolute, e.g. 0.002 = 0.2 points); `first`
// as for forward_path.
Selection forward_select(const std::vector<std::string>& mandatory, const std::vector<std::string>& candidates,
                         const std::function<double(const std::vector<std::string>&)>& score,
                         std::size_t max_features = 6, double min_gain = 0.002, std::size_t first = 0);

// The `first` of forward_select for the fit of an outer fold (FitContext::outer_group): consecutive
// folds, which run side by side, start half the candidates apart.
std::size_t first_candidate(const FitContext& context, std::size_t candidates);

}  // namespace volperf::model
