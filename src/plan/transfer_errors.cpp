#include "plan/transfer_errors.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "core/stats.hpp"
#include "plan/measured.hpp"

namespace volperf::plan {

namespace {

using ErrorsByCpu = std::map<int, std::vector<double>>;

std::vector<double> pooled(const ErrorsByCpu& by_cpu, const std::vector<int>& cpus) {
  std::vector<double> out;
  for (int c : cpus) out.insert(out.end(), by_cpu.at(c).begin(), by_cpu.at(c).end());
  std::sort(out.begin(), out.end());
  return out;
}

// The 80 % interval of sorted errors widened by `k` about their median.
std::pair<double, double> widened_interval(const std::vector<double>& sorted, double k) {
  const double median = stats::quantile(sorted, 0.5);
  const auto [lo, hi] = stats::conformal_band(sorted, 0.8);
  return {median + k * (lo - median), median + k * (hi - median)};
}

std::vector<int> without(const std::vector<int>& cpus, int c) {
  std::vector<int> out;
  for (int d : cpus)
    if (d != c) out.push_back(d);
  return out;
}

// Share of the pairs of each CPU in `cpus` inside the interval of the other CPUs' errors widened by the
// factor `k_for(that CPU)`.
double held_out_coverage(const ErrorsByCpu& by_cpu, const std::vector<int>& cpus, const std::function<double(int)>& k_for) {
  std::size_t inside = 0, checked = 0;
  for (int c : cpus) {
    const std::vector<int> others = without(cpus, c);
    if (others.empty()) continue;
    const auto [lo, hi] = widened_interval(pooled(by_cpu, others), k_for(c));
    for (double e : by_cpu.at(c)) ++checked, inside += lo <= e && e <= hi;
  }
  return checked ? double(inside) / double(checked) : model::missing;
}

// The smallest factor (steps of 5 %, at most max_transfer_widening) whose leave-one-CPU-out coverage among
// `cpus` reaches 80 %; 1 where fewer than two CPUs leave nothing to check.
double choose_widening(const ErrorsByCpu& by_cpu, const std::vector<int>& cpus) {
  if (cpus.size() < 2) return 1;
  for (double k = 1; k <= max_transfer_widening; k *= 1.05)
    if (held_out_coverage(by_cpu, cpus, [k](int) { return k; }) >= 0.8) return k;
  return max_transfer_widening;
}

}  // namespace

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
  for (const auto& [c, errors] : by_cpu) out.log_errors.insert(out.log_errors.end(), errors.begin(), errors.end());
  std::vector<int> all;
  for (const auto& [c, errors] : by_cpu) all.push_back(c);
  out.coverage_80_unwidened = held_out_coverage(by_cpu, all, [](int) { return 1.0; });
  out.widening = choose_widening(by_cpu, all);
  // Nested: the CPU checked takes no part in choosing the factor it is checked with.
  out.coverage_80 = held_out_coverage(by_cpu, all, [&](int c) { return choose_widening(by_cpu, without(all, c)); });
  std::sort(out.log_errors.begin(), out.log_errors.end());
  const double median = stats::quantile(out.log_errors, 0.5);
  for (double& e : out.log_errors) e = median + out.widening * (e - median);
  return out;
}

}  // namespace volperf::plan
