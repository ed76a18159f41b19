// nearest-gpu: an unseen GPU runs a workload like the most similar measured GPU of its vendor, corrected
// by an OLS fit of how time ratios follow spec ratios. Device-device time correlations are high (Bruder
// et al., TVCG 2020), so one well-chosen neighbour carries more information than a regression across
// all devices. Similarity is distance in the two roofline ceilings, log bandwidth and log(cores x
// clock); the correction terms are chosen by leave-one-GPU-out cross-validation inside the training
// set and fitted on nearest-neighbour pairs among the training GPUs only.
#include <algorithm>
#include <cmath>
#include <string_view>
#include <limits>
#include <map>

#include "core/stats.hpp"
#include "model/linear_model.hpp"
#include "model/model_impl.hpp"
#include "model/nearest_gpu.hpp"
#include "model/ols.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace nearest {

const std::vector<std::string> similarity = {"log_bw", "log_cores_clock"};
const std::vector<std::string> correction_pool = {"log_bw",           "log_mbw",         "log_cores_clock",
                                                  "log_cores",        "log_clock",       "log_flops",
                                                  "log_bw*log_size", "log_cores_clock*log_size"};

}  // namespace nearest

namespace {

using nearest::correction_pool;
using nearest::similarity;

struct Training {
  std::map<std::string, Device> devices;                     // by key
  std::map<std::string, std::map<std::string, double>> log_time;  // device key -> workload key -> log ms
  std::map<std::string, Workload> workloads;                 // by workload key
};

Training collect(const Dataset& data, const std::vector<std::size_t>& rows) {
  Training t;
  std::vector<const std::string*> wkey(data.workloads.size(), nullptr);  // workload keys, made once each
  std::vector<std::map<std::string, double>*> times(data.devices.size(), nullptr);
  for (std::size_t r : rows) {
    const auto& o = data.rows[r];
    const Device& d = data.devices[std::size_t(o.device)];
    auto& key = wkey[std::size_t(o.workload)];
    if (!key) key = &t.workloads.try_emplace(workload_key(data.workloads[std::size_t(o.workload)]),
                                             data.workloads[std::size_t(o.workload)]).first->first;
    auto& log_time = times[std::size_t(o.device)];
    if (!log_time) t.devices.try_emplace(d.key, d), log_time = &t.log_time[d.key];
    (*log_time)[*key] = std::log(o.time_ms);
  }
  return t;
}

double distance(const Device& a, const Device& b) {
  const Workload none;
  double sum = 0;
  for (const auto& f : similarity) {
    const double d = numeric_feature(f, a, none) - numeric_feature(f, b, none);
    if (std::isfinite(d)) sum += d * d;
  }
  return sum;
}

}  // namespace

// A different vendor is only a last resort: it costs more than any spec difference.
double nearest::neighbour_score(const Device& a, const Device& b) {
  return distance(a, b) + (b.vendor == a.vendor ? 0.0 : 1e6);
}

namespace {

// The training device most like `target` among those that ran `workload` (any workload when empty),
// preferring its vendor and skipping the excluded keys; nullptr when there is none.
const Device* nearest_device(const Training& t, const Device& target, const std::string& workload,
                             std::initializer_list<std::string_view> excluded) {
  const Device* best = nullptr;
  double best_score = std::numeric_limits<double>::infinity();
  for (const auto& [key, d] : t.devices) {
    if (std::find(excluded.begin(), excluded.end(), key) != excluded.end()) continue;
    if (!workload.empty() && !t.log_time.at(key).count(workload)) continue;
    const double score = nearest::neighbour_score(target, d);
    if (score < best_score) best_score = score, best = &d;
  }
  return best;
}

Eigen::RowVectorXd delta(const std::vector<std::string>& correction, const Device& to, const Device& from,
                         const Workload& w) {
  Eigen::RowVectorXd x(Eigen::Index(correction.size()));
  for (std::size_t j = 0; j < correction.size(); ++j)
    x[Eigen::Index(j)] = numeric_feature(correction[j], to, w) - numeric_feature(correction[j], from, w);
  return x;
}

// Correction coefficients from each training device and its nearest other training device.
Eigen::VectorXd fit_correction(const Training& t, const std::vector<std::string>& correction,
                               const std::string& exclude) {
  if (correction.empty()) return {};
  std::vector<Eigen::RowVectorXd> xs;
  std::vector<double> ys;
  for (const auto& [key, b] : t.devices) {
    if (key == exclude) continue;
    const Device* a = nearest_device(t, b, "", {exclude, key});
    if (!a) continue;
    for (const auto& [w, y] : t.log_time.at(key)) {
      const auto it = t.log_time.at(a->key).find(w);
      if (it == t.log_time.at(a->key).end()) continue;
      const auto x = delta(correction, b, *a, t.workloads.at(w));
      if (!x.allFinite()) continue;
      xs.push_back(x);
      ys.push_back(y - it->second);
    }
  }
  const Eigen::Index k = Eigen::Index(correction.size());
  if (Eigen::Index(xs.size()) < k) return Eigen::VectorXd::Zero(k);
  Eigen::MatrixXd x(Eigen::Index(xs.size()), k);
  Eigen::VectorXd y(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) x.row(i) = xs[std::size_t(i)], y[i] = ys[std::size_t(i)];
  OlsOptions options;
  options.intercept = false;
  options.diagnostics = false;  // the coefficients only
  return fit_ols(x, y, correction, options).coefficients;
}

// Rows of the cross-validation that the outer fold holds out.
std::size_t held_out_rows(const Dataset& data, const std::vector<std::size_t>& cv_rows, const FitContext& context) {
  std::size_t n = 0;
  for (std::size_t r : cv_rows) n += group_of(data, r, context) == context.outer_group;
  return n;
}

class NearestGpu : public Model {
 public:
  std::string name() const override { return "nearest-gpu"; }
  std::string description() const override {
    return "log time of the measured GPU of the same vendor nearest in log bandwidth and log(cores x clock), plus "
           "an OLS correction for the spec differences with terms chosen by nested leave-one-GPU-out CV";
  }
  std::vector<std::string> feature_set() const override {
    auto all = similarity;
    all.insert(all.end(), correction_pool.begin(), correction_pool.end());
    return all;
  }
  bool handles(Scheme scheme) const override { return scheme == Scheme::UnseenGpu; }

  void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext& context) override {
    train_ = collect(data, rows);
    inner_errors_.clear();
    if (context.exact_refits) {  // every inner fold refitted with fresh neighbour searches: O(n^4)
      correction_ = forward_select({}, correction_pool, [&](const std::vector<std::string>& c) { return score(c); }, 3)
                        .features;
      theta_ = fit_correction(train_, correction_, "");
      train_r2_ = in_sample_r2();
      if (context.intervals) {
        const auto held = exact_held(correction_);
        inner_errors_ = log_errors(held.predicted, held.measured);
      }
      return;
    }
    const auto make = [&] { return nearest::make_shared_part(data); };
    const auto shared = context.memo ? context.memo->get<nearest::Shared>("nearest-gpu", make) : make();
    const nearest::Table table = nearest::make_table(data, rows);
    auto indices = [](const std::vector<std::string>& c) {
      std::vector<int> out;
      for (const auto& f : c)
        out.push_back(int(std::find(correction_pool.begin(), correction_pool.end(), f) - correction_pool.begin()));
      return out;
    };
    // Inside an outer fold of a cross-validation, its inner folds come from one pair table of all GPUs.
    std::shared_ptr<const nearest::Table> all;
    if (context.memo && context.cv_rows && context.outer_group >= 0 &&
        rows.size() + held_out_rows(data, *context.cv_rows, context) == context.cv_rows->size())
      all = context.memo->get<nearest::Table>("nearest-gpu-table", [&] {
        return std::make_shared<const nearest::Table>(nearest::make_table(data, *context.cv_rows));
      });
    correction_ = forward_select({}, correction_pool,
                                 [&](const std::vector<std::string>& c) {
                                   nearest::Held held;
                                   if (all) {
                                     std::string key = "nearest-gpu-two-out";
                                     for (int j : indices(c)) key += ' ' + std::to_string(j);
                                     const auto two = context.memo->get<nearest::TwoOut>(key, [&] {
                                       return std::make_shared<const nearest::TwoOut>(all, shared, indices(c));
                                     });
                                     held = two->held(context.outer_group);
                                   } else {
                                     held = nearest::fast_score(table, *shared, indices(c));
                                   }
                                   return median_relative_error(held.predicted, held.measured);
                                 },
                                 3, 0.002, first_candidate(context, correction_pool.size()))
                      .features;
    const auto held = nearest::fast_score(table, *shared, indices(correction_), &theta_, &train_r2_);
    if (context.intervals) inner_errors_ = log_errors(held.predicted, held.measured);
  }
  std::vector<double> inner_log_errors() const override { return inner_errors_; }

  double predict_ms(const Device& device, const Workload& workload) const override {
    return predict(train_, device, workload, theta_, "");
  }

  std::vector<std::string> kept_features() const override {
    std::vector<std::string> kept;
    for (const auto& f : similarity) kept.push_back("nearest:" + f);
    kept.insert(kept.end(), correction_.begin(), correction_.end());
    return kept;
  }
  double train_r2() const override { return train_r2_; }

 private:
  double predict(const Training& t, const Device& device, const Workload& workload, const Eigen::VectorXd& theta,
                 const std::string& exclude) const {
    const std::string w = workload_key(workload);
    const Device* anchor = nearest_device(t, device, w, {exclude});
    if (!anchor) return missing;
    double value = t.log_time.at(anchor->key).at(w);
    if (theta.size()) value += delta(correction_, device, *anchor, workload).dot(theta);
    return std::exp(value);
  }

  // Leave-one-GPU-out inside the training set, the correction refitted without the held-out GPU.
  nearest::Held exact_held(const std::vector<std::string>& correction) {
    correction_ = correction;
    nearest::Held held;
    for (const auto& [key, d] : train_.devices) {
      const Eigen::VectorXd theta = fit_correction(train_, correction, key);
      for (const auto& [w, y] : train_.log_time.at(key)) {
        held.predicted.push_back(predict(train_, d, train_.workloads.at(w), theta, key));
        held.measured.push_back(std::exp(y));
      }
    }
    return held;
  }
  double score(const std::vector<std::string>& correction) {
    const auto held = exact_held(correction);
    return median_relative_error(held.predicted, held.measured);
  }

  double in_sample_r2() const {
    std::vector<double> measured, fitted;  // log ms
    for (const auto& [key, times] : train_.log_time)
      for (const auto& [w, y] : times) {
        const double p = predict(train_, train_.devices.at(key), train_.workloads.at(w), theta_, key);
        if (!std::isfinite(p)) continue;
        measured.push_back(y);
        fitted.push_back(std::log(p));
      }
    return stats::r_squared(measured, fitted);
  }

  Training train_;
  std::vector<std::string> correction_;
  Eigen::VectorXd theta_;
  double train_r2_ = missing;
  std::vector<double> inner_errors_;
};

}  // namespace

std::unique_ptr<Model> make_nearest_gpu() { return std::make_unique<NearestGpu>(); }

}  // namespace volperf::model
