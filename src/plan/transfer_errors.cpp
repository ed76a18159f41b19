#include "plan/transfer_errors.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/stats.hpp"
#include "plan/measured.hpp"

namespace volperf::plan {

TransferErrors cpu_to_gpu_errors(const model::Dataset& data) {
  TransferErrors out;
  std::map<int, std::vector<std::pair<int, double>>> by_workload;  // workload -> (device, ms)
  for (const auto& o : data.rows) by_workload[o.workload].push_back({o.device, o.time_ms});
  std::map<int, std::vector<double>> by_cpu;
  std::vector<char> cpu(data.devices.size(), 0), gpu(data.devices.size(), 0);
  for (const auto& [w, timings] : by_workload)
    for (const auto& [c, cpu_ms] : timings) {
      const auto& from = data.devices[std::size_t(c)];
      if (from.device_type != "cpu" || !(scaling_bandwidth(from) > 0)) continue;
      for (const auto& [g, gpu_ms] : timings) {
        const auto& to = data.devices[std::size_t(g)];
        if (to.device_type != "gpu" || !(to.vendor_bandwidth_gbs > 0)) continue;
        const double predicted = cpu_ms * scaling_bandwidth(from) / to.vendor_bandwidth_gbs;
        by_cpu[c].push_back(std::log(gpu_ms / predicted));
        cpu[std::size_t(c)] = gpu[std::size_t(g)] = 1;
      }
    }
  out.cpus = std::size_t(std::count(cpu.begin(), cpu.end(), 1));
  out.gpus = std::size_t(std::count(gpu.begin(), gpu.end(), 1));
  std::size_t inside = 0, checked = 0;
  for (const auto& [c, errors] : by_cpu) {
    out.log_errors.insert(out.log_errors.end(), errors.begin(), errors.end());
    std::vector<double> others;
    for (const auto& [d, e] : by_cpu)
      if (d != c) others.insert(others.end(), e.begin(), e.end());
    if (others.empty()) continue;
    std::sort(others.begin(), others.end());
    const double lo = stats::quantile(others, 0.1), hi = stats::quantile(others, 0.9);
    for (double e : errors) ++checked, inside += lo <= e && e <= hi;
  }
  std::sort(out.log_errors.begin(), out.log_errors.end());
  if (checked) out.coverage_80 = double(inside) / double(checked);
  return out;
}

}  // namespace volperf::plan
