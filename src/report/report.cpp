#include "report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "build_info.hpp"
#include "core/progress.hpp"
#include "core/util.hpp"

namespace volperf::report {

std::string percent(double fraction, int decimals) {
  if (!std::isfinite(fraction)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f %%", decimals, 100 * fraction);
  return buf;
}

std::string fixed(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

std::string title(const Report& r) {
  if (!r.train_source.empty())
    return "Transfer across suites: " + r.test_source + "'s " + r.to_type + " timings from a model learned on " +
           r.train_source + " (and " + r.test_source + "'s " + r.from_type + " timings only)";
  if (r.by_architecture) return "Leave one architecture out: predicting a GPU of an architecture no training GPU has";
  if (r.scheme == model::Scheme::Transfer)
    return "Transfer: predicting " + r.to_type + " devices from timings on " + r.from_type + " devices";
  return r.scheme == model::Scheme::UnseenGpu ? "Leave one GPU out: predicting an unseen GPU"
                                         : "Leave one workload out: predicting an unseen volume or input size";
}

std::string how_to_read(const Report& r) {
  if (!r.train_source.empty())
    return "Each model is fitted once, on every " + r.from_type + " and " + r.to_type + " timing of " + r.train_source +
           " and the " + r.from_type + " timings of " + r.test_source + " (so each of its workloads is known from its " +
           r.from_type + "s, as plan knows the ray caster from the collected CPUs), choosing its features by its own "
           "inner cross-validation there, and predicts every " + r.to_type + " timing of " + r.test_source +
           ", none of which it saw. The 80 % intervals are that inner cross-validation's errors; 'coverage 80' is "
           "the share of " + r.test_source + "'s timings inside them. Relative error is |predicted - measured| / measured.";
  const std::string held = r.by_architecture                        ? "every GPU of one architecture (the inner folds too)"
                           : r.scheme == model::Scheme::UnseenGpu   ? "one GPU (device)"
                           : r.scheme == model::Scheme::UnseenVolume ? "one workload (volume, or one kernel size)"
                                                             : "the " + r.to_type + " timings of one workload (its " +
                                                                   r.from_type + " timings stay in training, as a "
                                                                   "workload measured on " + r.from_type + "s only)";
  return "Each fold holds out " + held +
         ", fits every model on the rest (choosing its features by a cross-validation inside that training "
         "set only) and predicts the held-out timings. Every prediction carries an 80 % interval made of the "
         "errors of that inner cross-validation only (its 10th and 90th percentile of measured / predicted); "
         "'coverage 80' is the share of held-out measurements inside their interval (0.8 when the intervals "
         "mean what they say). Relative error is |predicted - measured| / measured; "
         "the median is the headline figure, the mean shows the tail. R^2 is over all held-out predictions "
         "in ms (dominated by the slowest workloads) and in log ms (every workload counts alike). "
         "'fit + CV' is the wall time of all fits and predictions of the cross-validation on this machine. "
         "A model that cannot predict a row (e.g. a per-workload model and an unseen workload) leaves it "
         "out of its figures; the 'predicted' column says how many it answered. naive-ratio is the "
         "reference: scale a known device's time by the bandwidth ratio (or a known size's by the size ratio).";
}

const model::Validation* Report::find(const std::string& name) const {
  for (const auto& v : validations)
    if (v.summary.model == name) return &v;
  return nullptr;
}

const model::Validation* Report::best() const {
  const model::Validation* best = nullptr;
  for (const auto& v : validations) {
    if (v.summary.model == "naive-ratio" || v.summary.predicted < 0.9 * double(v.summary.rows)) continue;
    if (!best || v.summary.median_rel_error < best->summary.median_rel_error) best = &v;
  }
  return best;
}

Report build(const model::Dataset& data, const model::FitContext& context, const std::vector<std::string>& models,
             bool with_ablation) {
  const model::Scheme scheme = context.selection;
  Report r;
  r.scheme = scheme;
  if (scheme == model::Scheme::Transfer) r.from_type = context.from_type, r.to_type = context.to_type;
  r.by_architecture = scheme == model::Scheme::UnseenGpu && context.by_architecture;
  r.data = &data;
  r.generated_at = util::utc_now_iso8601();
  r.tool_version = std::string(build::version) + " (" + build::git_revision + ")";
  std::vector<std::string> run;
  for (const auto& name : models)
    (model::make_model(name)->handles(scheme) ? run : r.not_applicable).push_back(name);
  const bool ablation = with_ablation && scheme != model::Scheme::Transfer && !r.by_architecture;
  // One line for the whole report: a model's folds are its units of work, and the ablation's many
  // fixed-feature cross-validations count as one model (they cost about as much as one).
  const std::size_t folds = model::fold_count(data, context), ablations = ablation ? model::ablation_size(data, scheme) : 0;
  progress::Task task("report " + model::to_string(scheme), double((run.size() + (ablations ? 1 : 0)) * folds));
  for (std::size_t i = 0; i < run.size(); ++i) {
    task.stage(run[i] + " (model " + std::to_string(i + 1) + "/" + std::to_string(run.size()) + ")");
    r.validations.push_back(model::cross_validate(run[i], data, context));
  }
  if (ablation) {
    task.stage("ablation", 1.0 / double(std::max<std::size_t>(ablations, 1)));
    r.ablation = model::ablation(data, scheme);
  }
  return r;
}

Report build_cross_suite(const model::Dataset& data, const model::FitContext& context, const std::vector<std::string>& models,
                         const std::string& train_source, const std::string& test_source) {
  Report r;
  r.scheme = model::Scheme::Transfer;
  r.from_type = context.from_type, r.to_type = context.to_type;
  r.train_source = train_source, r.test_source = test_source;
  r.data = &data;
  r.generated_at = util::utc_now_iso8601();
  r.tool_version = std::string(build::version) + " (" + build::git_revision + ")";
  progress::Task task("report transfer " + train_source + " -> " + test_source, double(models.size()));
  for (std::size_t i = 0; i < models.size(); ++i) {
    if (!model::make_model(models[i])->handles(model::Scheme::Transfer)) {
      r.not_applicable.push_back(models[i]);
      continue;
    }
    task.stage(models[i] + " (model " + std::to_string(i + 1) + "/" + std::to_string(models.size()) + ")");
    r.validations.push_back(model::cross_suite(models[i], data, train_source, test_source, context));
  }
  return r;
}

}  // namespace volperf::report
