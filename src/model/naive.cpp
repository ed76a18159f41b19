// naive-ratio: the reference every model must beat. An unseen GPU takes the time of the measured GPU
// with the closest vendor bandwidth, scaled by the bandwidth ratio; an unseen workload takes the time
// of the same device on the closest-sized workload of its family, scaled by the size ratio.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "model/linear_model.hpp"
#include "model/model_impl.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace {

struct Known {
  double key;  // vendor bandwidth (by workload) or workload bytes (by device and family)
  double ms;
  int group;          // the inner cross-validation group of its row
  std::size_t order;  // position among the training rows: the first of equally close ones wins
};

// Sorted by key, so the closest in log ratio is found next to the target's position.
using Known_list = std::vector<Known>;

// The entry closest to `target` in |log(key / target)|, skipping group `skip`; the first in training
// order among equally close ones (as a scan in training order finds it); nullptr when none.
const Known* closest(const Known_list& list, double target, int skip) {
  const Known* best = nullptr;
  double gap = std::numeric_limits<double>::infinity();
  auto consider = [&](const Known& k) {  // false once further entries can only be further away
    if (k.group == skip && skip >= 0) return true;
    const double g = std::fabs(std::log(k.key / target));
    if (g > gap) return false;
    if (g < gap || (g == gap && best && k.order < best->order)) gap = g, best = &k;
    return true;
  };
  const auto pos = std::lower_bound(list.begin(), list.end(), target, [](const Known& k, double t) { return k.key < t; });
  for (auto it = pos; it != list.begin();)
    if (!consider(*--it)) break;
  for (auto it = pos; it != list.end(); ++it)
    if (!consider(*it)) break;
  return best;
}

class NaiveRatio : public Model {
 public:
  std::string name() const override { return "naive-ratio"; }
  std::string description() const override {
    return "unseen GPU: time of the closest-bandwidth measured GPU x bandwidth ratio; unseen workload: time of "
           "the closest-sized workload of the same family on the same device x size ratio";
  }
  std::vector<std::string> feature_set() const override { return {"bw", "size"}; }
  bool handles(Scheme) const override { return true; }

  void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext& context) override {
    by_workload_.clear();
    by_device_family_.clear();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& o = data.rows[rows[i]];
      const Device& d = data.devices[std::size_t(o.device)];
      const Workload& w = data.workloads[std::size_t(o.workload)];
      const int group = group_of(data, rows[i], context);
      // An entry whose key is NaN or not positive is never the closest: leave it out of the sorted lists.
      if (d.vendor_bandwidth_gbs > 0) by_workload_[workload_key(w)].push_back({d.vendor_bandwidth_gbs, o.time_ms, group, i});
      if (w.bytes > 0) by_device_family_[family_key(d, w)].push_back({w.bytes, o.time_ms, group, i});
    }
    for (auto* lists : {&by_workload_, &by_device_family_})
      for (auto& [key, list] : *lists)
        std::stable_sort(list.begin(), list.end(), [](const Known& a, const Known& b) { return a.key < b.key; });
    inner_errors_.clear();
    // exact_refits: none, so the cross-validation refits the inner folds itself (the reference).
    if (!context.intervals || context.exact_refits) return;
    // Each training row predicted without its group: the inner cross-validation, no refits needed.
    std::vector<double> predicted, measured;
    for (std::size_t r : rows) {
      const int group = group_of(data, r, context);
      if (group < 0) continue;
      const auto& o = data.rows[r];
      predicted.push_back(predict(data.devices[std::size_t(o.device)], data.workloads[std::size_t(o.workload)], group));
      measured.push_back(o.time_ms);
    }
    inner_errors_ = log_errors(predicted, measured);
  }

  double predict_ms(const Device& device, const Workload& workload) const override {
    return predict(device, workload, -1);
  }
  std::vector<std::string> kept_features() const override { return {"bw", "size"}; }
  double train_r2() const override { return missing; }
  std::vector<double> inner_log_errors() const override { return inner_errors_; }

 private:
  static std::string family_key(const Device& d, const Workload& w) {
    return d.key + '\x1f' + w.source + '\x1f' + w.family;
  }

  // Without the training rows of group `skip` (none when negative).
  double predict(const Device& device, const Workload& workload, int skip) const {
    if (auto it = by_workload_.find(workload_key(workload)); it != by_workload_.end())
      if (const Known* best = closest(it->second, device.vendor_bandwidth_gbs, skip))
        return best->ms * best->key / device.vendor_bandwidth_gbs;
    const auto it = by_device_family_.find(family_key(device, workload));
    if (it == by_device_family_.end()) return missing;
    const Known* best = closest(it->second, workload.bytes, skip);
    return best ? best->ms * workload.bytes / best->key : missing;
  }

  std::map<std::string, Known_list> by_workload_, by_device_family_;
  std::vector<double> inner_errors_;
};

}  // namespace

std::unique_ptr<Model> make_naive_ratio() { return std::make_unique<NaiveRatio>(); }

}  // namespace volperf::model
