#include "plan/subset.hpp"

#include <map>

namespace volperf::plan {

model::Dataset subset(const model::Dataset& data,
                      const std::function<bool(const model::Device&, const model::Workload&)>& keep) {
  model::Dataset out;
  std::map<int, int> devices, workloads;
  for (const auto& o : data.rows) {
    const auto& d = data.devices[std::size_t(o.device)];
    const auto& w = data.workloads[std::size_t(o.workload)];
    if (!keep(d, w)) continue;
    auto [di, new_device] = devices.emplace(o.device, int(out.devices.size()));
    if (new_device) out.devices.push_back(d);
    auto [wi, new_workload] = workloads.emplace(o.workload, int(out.workloads.size()));
    if (new_workload) out.workloads.push_back(w);
    out.rows.push_back({di->second, wi->second, o.time_ms, o.frames});
  }
  return out;
}

}  // namespace volperf::plan
