// The benchmark table, run in order, with each result handed out as soon as it exists.
#include <algorithm>

#include "bench/benchmark.hpp"
#include "core/error.hpp"

namespace volperf::bench {
namespace {

BenchmarkTable make_table(const Settings& settings) {
  BenchmarkTable table;
  add_stream_benchmarks(table, settings);
  add_fp32_benchmarks(table, settings);
  add_launch_benchmarks(table);
  return table;
}

void keep_best(std::optional<double>& best, const BenchResult& r) {
  if (r.ok() && (!best || *r.value > *best)) best = r.value;
}

}  // namespace

std::vector<std::string> metric_names() {
  std::vector<std::string> names;
  for (const auto& b : make_table(resolve({}))) {
    if (std::find(names.begin(), names.end(), b->metric()) == names.end()) names.push_back(b->metric());
  }
  return names;
}

nlohmann::json resolved_settings(const BenchOptions& options) {
  const Settings s = resolve(options);
  return {{"quick", s.quick},           {"widths", s.widths},           {"array_bytes", s.array_bytes},
          {"budget_s", s.budget_s},     {"warmup", s.warmup},           {"min_samples", s.min_samples},
          {"max_samples", s.max_samples}, {"seed", s.seed},             {"only", options.only}};
}

std::size_t BenchReport::failed() const {
  return std::size_t(std::count_if(results.begin(), results.end(), [](auto& r) { return r.status == "failed"; }));
}

void check_options(const BenchOptions& options) {
  resolve(options);
  const auto known = metric_names();
  for (const auto& name : options.only)
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail_usage("unknown benchmark '" + name + "' (known: " + list + ")");
    }
}

BenchReport run_benchmarks(device::Session& session, const BenchOptions& options, const ResultCallback& on_result) {
  check_options(options);
  const Settings settings = resolve(options);
  BenchReport report;
  report.device = device::to_json(session.info());
  BenchmarkTable table = make_table(settings);
  for (auto& benchmark : table) {
    if (!options.only.empty() &&
        std::find(options.only.begin(), options.only.end(), benchmark->metric()) == options.only.end())
      continue;
    BenchResult result = measure(*benchmark, session, settings);
    benchmark.reset();  // frees its buffers (the shared stream arrays with the last stream benchmark)
    if (result.metric.starts_with("bandwidth_")) keep_best(report.best_bandwidth_gbs, result);
    if (result.metric == "fp32_mad") keep_best(report.best_fp32_gflops, result);
    if (result.metric == "launch_latency" && result.ok()) report.launch_latency_us = result.value;
    if (on_result) on_result(result);
    report.results.push_back(std::move(result));
  }
  return report;
}

}  // namespace volperf::bench
