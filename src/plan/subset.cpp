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

std::size_t count_device_type(const model::Dataset& data, const std::string& type) {
  std::size_t n = 0;
  for (const auto& d : data.devices) n += d.device_type == type;
  return n;
}

model::Dataset imported_timings(const store::Database& db, bool with_cpus) {
  const auto all = model::load_dataset(db, {.source = std::nullopt, .device_type = std::nullopt, .image_pixels = std::nullopt});
  return subset(all, [with_cpus](const model::Device& d, const model::Workload& w) {
    return w.source != "collected" && (d.device_type == "gpu" || (with_cpus && d.device_type == "cpu"));
  });
}

}  // namespace volperf::plan
