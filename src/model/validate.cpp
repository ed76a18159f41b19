#include "model/validate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <set>

#include "core/stats.hpp"
#include "model/features.hpp"
#include "model/linear_model.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace {

double r_squared(const std::vector<double>& predicted, const std::vector<double>& measured, bool logs) {
  double mean = 0, n = 0;
  for (std::size_t i = 0; i < measured.size(); ++i)
    if (std::isfinite(predicted[i]) && (!logs || predicted[i] > 0)) mean += logs ? std::log(measured[i]) : measured[i], ++n;
  if (n < 2) return missing;
  mean /= n;
  double rss = 0, tss = 0;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    if (!std::isfinite(predicted[i]) || (logs && predicted[i] <= 0)) continue;
    const double m = logs ? std::log(measured[i]) : measured[i], p = logs ? std::log(predicted[i]) : predicted[i];
    rss += (p - m) * (p - m);
    tss += (m - mean) * (m - mean);
  }
  return tss > 0 ? 1 - rss / tss : missing;
}

double median_of_finite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  return v.empty() ? missing : stats::median(std::move(v));
}

}  // namespace

Validation cross_validate(const ModelFactory& make, const Dataset& data, Scheme scheme) {
  Validation v;
  const auto probe = make();
  v.summary.model = probe->name();
  v.summary.scheme = scheme;
  v.summary.rows = data.rows.size();
  v.summary.applicable = probe->handles(scheme);

  std::map<int, std::vector<std::size_t>> groups;
  for (std::size_t r = 0; r < data.rows.size(); ++r) groups[group_of(data, r, scheme)].push_back(r);
  const auto start = std::chrono::steady_clock::now();
  for (const auto& [group, test] : groups) {
    const std::set<std::size_t> held(test.begin(), test.end());
    std::vector<std::size_t> train;
    for (std::size_t r = 0; r < data.rows.size(); ++r)
      if (!held.count(r)) train.push_back(r);
    FoldInfo fold;
    fold.held_out = scheme == Scheme::Logo ? data.devices[std::size_t(group)].name
                                           : data.workloads[std::size_t(group)].name;
    const auto fold_start = std::chrono::steady_clock::now();
    std::vector<double> predicted, measured;
    if (v.summary.applicable) {
      auto model = make();
      model->fit(data, train, {scheme});
      fold.kept = model->kept_features();
      fold.train_r2 = model->train_r2();
      for (std::size_t r : test) {
        const auto& o = data.rows[r];
        predicted.push_back(model->predict_ms(data.devices[std::size_t(o.device)], data.workloads[std::size_t(o.workload)]));
        measured.push_back(o.time_ms);
      }
    } else {
      for (std::size_t r : test) predicted.push_back(missing), measured.push_back(data.rows[r].time_ms);
    }
    fold.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - fold_start).count();
    std::vector<double> errors;
    for (std::size_t k = 0; k < test.size(); ++k) {
      HeldOutPrediction p{test[k], measured[k], predicted[k], missing};
      if (std::isfinite(p.predicted_ms)) p.rel_error = relative_error(p.predicted_ms, p.measured_ms);
      errors.push_back(p.rel_error);
      v.predictions.push_back(p);
    }
    fold.test_r2 = r_squared(predicted, measured, false);
    fold.median_rel_error = median_of_finite(errors);
    v.folds.push_back(std::move(fold));
  }
  v.summary.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  std::vector<double> errors, predicted, measured;
  std::map<std::string, std::vector<double>> by_vendor;
  for (const auto& p : v.predictions) {
    predicted.push_back(p.predicted_ms);
    measured.push_back(p.measured_ms);
    if (!std::isfinite(p.rel_error)) continue;
    errors.push_back(p.rel_error);
    by_vendor[data.devices[std::size_t(data.rows[p.row].device)].vendor].push_back(p.rel_error);
  }
  v.summary.predicted = errors.size();
  if (!errors.empty()) {
    v.summary.median_rel_error = stats::median(errors);
    v.summary.mean_rel_error = std::accumulate(errors.begin(), errors.end(), 0.0) / double(errors.size());
  }
  v.summary.r2 = r_squared(predicted, measured, false);
  v.summary.r2_log = r_squared(predicted, measured, true);
  for (auto& [vendor, e] : by_vendor) v.summary.median_by_vendor[vendor] = stats::median(std::move(e));
  return v;
}

Validation cross_validate(const std::string& model, const Dataset& data, Scheme scheme) {
  make_model(model);  // unknown names fail here, before any work
  return cross_validate([&] { return make_model(model); }, data, scheme);
}

std::vector<AblationRow> ablation(const Dataset& data, Scheme scheme) {
  std::vector<std::vector<std::string>> choices;
  if (scheme == Scheme::Lovo) {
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
  std::vector<AblationRow> out;
  for (bool log_time : {false, true})
    for (const auto& features : choices) {
      bool available = true;  // every feature must exist for at least one row
      for (const auto& f : features) {
        bool any = false;
        for (const auto& o : data.rows)
          any = any || std::isfinite(numeric_feature(f, data.devices[std::size_t(o.device)],
                                                     data.workloads[std::size_t(o.workload)]));
        available = available && any;
      }
      if (!available) continue;
      LinearSpec spec{"ablation", "", log_time,
                      scheme == Scheme::Lovo ? LinearSpec::Pool::All : LinearSpec::Pool::PerWorkload, features, {}};
      const auto v = cross_validate([&] { return std::make_unique<LinearModel>(spec); }, data, scheme);
      AblationRow row;
      for (const auto& f : features) row.label += (row.label.empty() ? "" : ", ") + f;
      row.features = features;
      row.log_time = log_time;
      row.folds = v.folds;
      std::vector<double> train, test;
      for (const auto& f : v.folds) train.push_back(f.train_r2), test.push_back(f.test_r2);
      row.train_r2 = median_of_finite(train);
      row.test_r2 = median_of_finite(test);
      row.median_rel_error = v.summary.median_rel_error;
      out.push_back(std::move(row));
    }
  return out;
}

}  // namespace volperf::model
