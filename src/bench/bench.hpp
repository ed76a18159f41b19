#pragma once
// Micro-benchmarks of a device: memory bandwidth (copy, scale, add, triad, read), FP32 multiply-add
// throughput and kernel launch latency. Every result carries a status; a wrong kernel output is a
// failed row, never a number. The method is described in docs/collector.md ("Micro-benchmarks").
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "device/session.hpp"
#include "store/database.hpp"

namespace volperf::bench {

// Test hook: feeds a kernel input that differs from the host's copy, so verification must fail.
enum class Fault { None, CorruptInput };

struct BenchOptions {
  bool quick = false;                      // smaller arrays, shorter budgets, fewer widths
  std::vector<int> widths;                 // vector widths; empty: 1, 2, 4, 8, 16 (quick: 1, 4, 16)
  std::uint64_t array_bytes = 0;           // bytes per bandwidth array; 0: 256 MiB (quick: 128 MiB)
  double budget_s = 0;                     // timed batch per benchmark; 0: 0.25 s (quick: 0.04 s)
  int warmup = 0;                          // warm-up launches; 0: 2 (quick: 1)
  int min_samples = 5, max_samples = 400;  // bounds on the calibrated batch
  std::vector<std::string> only;           // metric names to run (e.g. "bandwidth_triad"); empty: all
  std::uint64_t seed = 0x766f6c70;         // random input data
  Fault fault = Fault::None;
};

struct BenchResult {
  std::string metric;  // bandwidth_copy|scale|add|triad|read, fp32_mad, launch_latency, launch_latency_event
  int width = 1;
  std::string unit;    // GB/s (1e9 bytes/s), GFLOPS, us
  std::string status;  // ok, unsupported, failed
  std::string reason;  // why, unless ok
  std::optional<double> value, min, max, mad, cv;  // value = median; all in `unit`; only when ok
  std::size_t n = 0;
  std::string timer;  // device (OpenCL profiling events) or host (steady clock)
  std::optional<std::uint64_t> bytes_per_launch, flops_per_launch;
  std::vector<double> samples;  // one per timed launch, in `unit`
  double wall_s = 0;            // whole benchmark: preparation, warm-up, batch and verification
  bool high_variance() const { return cv && *cv > 0.05; }
  bool ok() const { return status == "ok"; }
};

// Status ok and the statistics of `samples` (the median is the value); the result keeps the samples.
void set_ok(BenchResult& result, std::vector<double> samples);

struct BenchReport {
  nlohmann::json device;  // device::to_json of the measured device
  std::vector<BenchResult> results;
  std::optional<double> best_bandwidth_gbs, best_fp32_gflops, launch_latency_us;
  std::size_t failed() const;
};

using ResultCallback = std::function<void(const BenchResult&)>;

// Runs the benchmark table on the session's device; `on_result` sees each result as it finishes
// (so callers can store it before the next one starts). Only Error(Usage) for bad options escapes.
BenchReport run_benchmarks(device::Session& session, const BenchOptions& options, const ResultCallback& on_result = {});

// Throws Error(Usage) for options run_benchmarks would refuse, so a command can check before it
// opens the database.
void check_options(const BenchOptions& options);

// The options with every default filled in (widths, array_bytes, budget_s, warmup, sample bounds,
// seed), as recorded in a run's parameters.
nlohmann::json resolved_settings(const BenchOptions& options);

// The names run_benchmarks knows, for --only style selections and their error messages.
std::vector<std::string> metric_names();

// One device_measurement row; its own statement, so it is durable when this returns.
void store_result(const store::Database& db, std::int64_t run_id, std::int64_t device_id, const BenchResult& result);

// The device's most recent ok figure of each kind (best bandwidth row, best fp32_mad row,
// launch_latency), each from the newest run that measured it, so a run of only some benchmarks does
// not hide the others; run_uuid and measured_at name the newest of those runs.
struct MeasuredFigure {
  double value = 0;
  std::string run_uuid, measured_at;
};
struct MeasuredFigures {
  std::optional<MeasuredFigure> bandwidth_gbs, fp32_gflops, launch_latency_us;
  std::string measured_at, run_uuid;
};
std::optional<MeasuredFigures> latest_figures(const store::Database& db, const std::string& fingerprint);

nlohmann::json to_json(const BenchResult& result);
nlohmann::json to_json(const BenchReport& report);

}  // namespace volperf::bench
