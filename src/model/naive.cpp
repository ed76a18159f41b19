// naive-ratio: the reference every model must beat. An unseen GPU takes the time of the measured GPU
// with the closest vendor bandwidth, scaled by the bandwidth ratio; an unseen workload takes the time
// of the same device on the closest-sized workload of its family, scaled by the size ratio.
#include <cmath>
#include <limits>
#include <map>

#include "model/linear_model.hpp"
#include "model/model_impl.hpp"

namespace volperf::model {
namespace {

struct Known {
  Device device;
  Workload workload;
  double ms;
};

class NaiveRatio : public Model {
 public:
  std::string name() const override { return "naive-ratio"; }
  std::string description() const override {
    return "unseen GPU: time of the closest-bandwidth measured GPU x bandwidth ratio; unseen workload: time of "
           "the closest-sized workload of the same family on the same device x size ratio";
  }
  std::vector<std::string> feature_set() const override { return {"bw", "size"}; }
  bool handles(Scheme) const override { return true; }

  void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext&) override {
    by_workload_.clear();
    by_device_family_.clear();
    for (std::size_t r : rows) {
      const auto& o = data.rows[r];
      Known k{data.devices[std::size_t(o.device)], data.workloads[std::size_t(o.workload)], o.time_ms};
      by_workload_[workload_key(k.workload)].push_back(k);
      by_device_family_[k.device.key + '\x1f' + k.workload.source + '\x1f' + k.workload.family].push_back(k);
    }
  }

  double predict_ms(const Device& device, const Workload& workload) const override {
    if (auto it = by_workload_.find(workload_key(workload)); it != by_workload_.end()) {
      const Known* best = nullptr;
      double gap = std::numeric_limits<double>::infinity();
      for (const Known& k : it->second) {
        const double g = std::fabs(std::log(k.device.vendor_bandwidth_gbs / device.vendor_bandwidth_gbs));
        if (g < gap) gap = g, best = &k;
      }
      if (best) return best->ms * best->device.vendor_bandwidth_gbs / device.vendor_bandwidth_gbs;
    }
    const auto it = by_device_family_.find(device.key + '\x1f' + workload.source + '\x1f' + workload.family);
    if (it == by_device_family_.end()) return missing;
    const Known* best = nullptr;
    double gap = std::numeric_limits<double>::infinity();
    for (const Known& k : it->second) {
      const double g = std::fabs(std::log(k.workload.bytes / workload.bytes));
      if (g < gap) gap = g, best = &k;
    }
    return best ? best->ms * workload.bytes / best->workload.bytes : missing;
  }
  std::vector<std::string> kept_features() const override { return {"bw", "size"}; }
  double train_r2() const override { return missing; }

 private:
  std::map<std::string, std::vector<Known>> by_workload_, by_device_family_;
};

}  // namespace

std::unique_ptr<Model> make_naive_ratio() { return std::make_unique<NaiveRatio>(); }

}  // namespace volperf::model
