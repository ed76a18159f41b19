#include "model/validate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <set>

#include "core/progress.hpp"
#include "core/stats.hpp"
#include "core/util.hpp"
#include "model/ablation_loo.hpp"
#include "model/features.hpp"
#include "model/linear_model.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace {

double median_of_finite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  return v.empty() ? missing : stats::median(std::move(v));
}

}  // namespace

Validation cross_validate(const ModelFactory& make, const Dataset& data, const FitContext& context) {
  Validation v;
  const auto probe = make();
  v.summary.model = probe->name();
  v.summary.scheme = context.selection;
  v.summary.applicable = probe->handles(context.selection);

  const auto start = std::chrono::steady_clock::now();
  FoldRun run = run_folds(make, data, context, v.summary.applicable, v.summary.model);
  v.summary.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  v.predictions = std::move(run.predictions);
  v.folds = std::move(run.folds);
  v.summary.rows = v.predictions.size();

  summarize_predictions(data, v.predictions, v.summary);
  return v;
}

void summarize_predictions(const Dataset& data, const std::vector<HeldOutPrediction>& predictions, Summary& summary) {
  summary.rows = predictions.size();
  std::vector<double> errors, predicted, measured;
  std::map<std::string, std::vector<double>> by_vendor;
  std::size_t inside = 0;
  for (const auto& p : predictions) {
    predicted.push_back(p.predicted_ms);
    measured.push_back(p.measured_ms);
    if (std::isfinite(p.low_ms) && std::isfinite(p.high_ms)) {
      ++summary.with_interval;
      inside += p.low_ms <= p.measured_ms && p.measured_ms <= p.high_ms;
    }
    if (!std::isfinite(p.rel_error)) continue;
    errors.push_back(p.rel_error);
    by_vendor[data.devices[std::size_t(data.rows[p.row].device)].vendor].push_back(p.rel_error);
  }
  summary.predicted = errors.size();
  if (summary.with_interval) summary.coverage_80 = double(inside) / double(summary.with_interval);
  if (!errors.empty()) {
    summary.median_rel_error = stats::median(errors);
    summary.mean_rel_error = std::accumulate(errors.begin(), errors.end(), 0.0) / double(errors.size());
  }
  summary.r2 = held_out_r2(predicted, measured, false);
  summary.r2_log = held_out_r2(predicted, measured, true);
  for (auto& [vendor, e] : by_vendor) summary.median_by_vendor[vendor] = stats::median(std::move(e));
}

Validation cross_suite(const std::string& model, const Dataset& data, const std::string& train_source,
                       const std::string& test_source, const FitContext& context) {
  make_model(model);  // unknown names fail here, before any work
  if (train_source == test_source) throw std::invalid_argument("the training and test sources must differ");
  FitContext c = context;
  c.selection = Scheme::Transfer;
  std::vector<std::size_t> train, test;
  for (std::size_t r = 0; r < data.rows.size(); ++r) {
    const auto& source = data.workloads[std::size_t(data.rows[r].workload)].source;
    const auto& type = data.devices[std::size_t(data.rows[r].device)].device_type;
    if (type != c.from_type && type != c.to_type) continue;
    if (source == train_source) train.push_back(r);
    // The test suite's source-type times of its own workloads, as plan has the ray caster's CPU times;
    // never its target-type times, which are what is predicted.
    else if (source == test_source && type == c.from_type) train.push_back(r);
    else if (source == test_source && type == c.to_type) test.push_back(r);
  }
  if (test.empty()) throw std::invalid_argument("source '" + test_source + "' has no " + c.to_type + " timings to predict");
  bool trains = false;
  for (std::size_t r : train) trains = trains || data.workloads[std::size_t(data.rows[r].workload)].source == train_source;
  if (!trains) throw std::invalid_argument("source '" + train_source + "' has no " + c.from_type + " or " + c.to_type + " timings");
  Validation v;
  const auto probe = make_model(model);
  v.summary.model = probe->name();
  v.summary.scheme = Scheme::Transfer;
  v.summary.applicable = probe->handles(Scheme::Transfer);
  const auto start = std::chrono::steady_clock::now();
  FoldRun run = run_split([&] { return make_model(model); }, data, train, test, c, train_source + " -> " + test_source);
  v.summary.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  v.predictions = std::move(run.predictions);
  v.folds = std::move(run.folds);
  summarize_predictions(data, v.predictions, v.summary);
  return v;
}

Validation cross_validate(const ModelFactory& make, const Dataset& data, Scheme scheme) {
  return cross_validate(make, data, FitContext{scheme});
}

Validation cross_validate(const std::string& model, const Dataset& data, const FitContext& context) {
  make_model(model);  // unknown names fail here, before any work
  return cross_validate([&] { return make_model(model); }, data, context);
}

Validation cross_validate(const std::string& model, const Dataset& data, Scheme scheme) {
  return cross_validate(model, data, FitContext{scheme});
}

namespace {

// The ablation's feature choices that the data have (every feature present in at least one row).
std::vector<std::vector<std::string>> ablation_choices(const Dataset& data, Scheme scheme) {
  std::vector<std::vector<std::string>> choices;
  if (scheme == Scheme::UnseenVolume) {
    for (const char* volume : {"res", "size", "log_size", "log_res", "fill"})  // Table 4.7 (and fill, 4.8)
      choices.push_back({"bw", "cores", volume});
    choices.push_back({"bw", "cores", "log_res", "log_size"});
    choices.push_back({"bw", "flops", "log_size"});  // Table 4.8
    choices.push_back({"bw", "cores", "flops", "log_size"});
    choices.push_back({"bw", "cores", "fill", "log_size"});
    choices.push_back({"log_bw", "log_cores", "log_size"});
    choices.push_back({"log_bw", "log_flops", "log_size"});
  } else {
    for (std::vector<std::string> c : std::vector<std::vector<std::string>>{
             {"bw"}, {"bw", "cores"}, {"bw", "log_cores"}, {"bw", "sqrt_cores"}, {"bw", "flops"},
             {"bw", "cores", "flops"}, {"log_bw", "log_cores"}, {"log_bw", "log_flops"}, {"log_bw", "log_cores_clock"}})
      choices.push_back(c);
  }
  std::vector<std::vector<std::string>> available;
  for (const auto& features : choices) {
    bool ok = true;
    for (const auto& f : features) {
      bool any = false;
      for (const auto& o : data.rows)
        any = any || std::isfinite(numeric_feature(f, data.devices[std::size_t(o.device)], data.workloads[std::size_t(o.workload)]));
      ok = ok && any;
    }
    if (ok) available.push_back(features);
  }
  return available;
}

}  // namespace

std::size_t ablation_size(const Dataset& data, Scheme scheme) { return 2 * ablation_choices(data, scheme).size(); }

std::vector<AblationRow> ablation(const Dataset& data, Scheme scheme, bool exact_refits) {
  const auto choices = ablation_choices(data, scheme);
  std::vector<AblationRow> out;
  for (bool log_time : {false, true})
    for (const auto& features : choices) {
      LinearSpec spec{"ablation", "", log_time,
                      scheme == Scheme::UnseenVolume ? LinearSpec::Pool::All : LinearSpec::Pool::PerWorkload, features, {}};
      FitContext context{scheme};
      context.intervals = false;  // the ablation reports errors, not intervals
      // Unseen-GPU folds from one fit per workload; the folds refitted where that does not apply.
      std::optional<FoldRun> run;
      if (scheme == Scheme::UnseenGpu && !exact_refits) run = unseen_gpu_ablation_folds(data, spec);
      if (!run) {
        Validation v = cross_validate([&] { return std::make_unique<LinearModel>(spec); }, data, context);
        run = FoldRun{std::move(v.predictions), std::move(v.folds)};
      } else {
        for (std::size_t i = 0; i < run->folds.size(); ++i) progress::advance("");  // its folds, done at once
      }
      AblationRow row;
      row.label = util::join(features, ", ");
      row.features = features;
      row.log_time = log_time;
      row.folds = run->folds;
      std::vector<double> train, test, errors;
      for (const auto& f : run->folds) train.push_back(f.train_r2), test.push_back(f.test_r2);
      for (const auto& p : run->predictions) errors.push_back(p.rel_error);
      row.train_r2 = median_of_finite(train);
      row.test_r2 = median_of_finite(test);
      row.median_rel_error = median_of_finite(errors);  // as cross_validate's summary: the finite errors
      out.push_back(std::move(row));
    }
  return out;
}

}  // namespace volperf::model
