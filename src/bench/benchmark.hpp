#pragma once
// The one interface every micro-benchmark implements, and the table that lists them.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench.hpp"

namespace volperf::bench {

// Thrown by prepare() when the device cannot run this configuration; becomes an 'unsupported' row.
struct Unsupported : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The options with every default filled in.
struct Settings {
  bool quick = false;
  std::vector<int> widths;
  std::uint64_t array_bytes = 0;
  double budget_s = 0;
  int warmup = 0, min_samples = 0, max_samples = 0;
  std::uint64_t seed = 0;
  Fault fault = Fault::None;
};
Settings resolve(const BenchOptions& options);

// Which clock a sample comes from.
enum class Clock {
  Kernel,       // profiling START..END where the queue profiles, host steady clock otherwise
  Host,         // host steady clock from before the enqueue to after the wait
  QueuedToEnd,  // profiling QUEUED..END: the runtime's own view of enqueue to completion
};

struct Work {
  std::uint64_t bytes = 0, flops = 0;  // per launch
};

class Benchmark {
 public:
  virtual ~Benchmark() = default;
  virtual std::string metric() const = 0;
  virtual int width() const = 0;
  virtual std::string unit() const = 0;
  virtual Clock clock() const { return Clock::Kernel; }
  // Allocates and fills buffers and builds the kernel; throws Unsupported when the device cannot.
  virtual void prepare(device::Session& session, const Settings& settings) = 0;
  virtual Work work() const = 0;
  virtual cl::Event launch(cl::CommandQueue& queue) = 0;
  // Compares the last launch's output with the host-computed value; empty when right, else why not.
  virtual std::string verify(cl::CommandQueue& queue) = 0;
  // One launch's duration in the benchmark's unit.
  virtual double value(double seconds) const = 0;
};

using BenchmarkTable = std::vector<std::unique_ptr<Benchmark>>;

void add_stream_benchmarks(BenchmarkTable& table, const Settings& settings);
void add_fp32_benchmarks(BenchmarkTable& table, const Settings& settings);
void add_launch_benchmarks(BenchmarkTable& table);

// Warm-up, calibration and the timed batch of one prepared benchmark; fills status and statistics.
BenchResult measure(Benchmark& benchmark, device::Session& session, const Settings& settings);

// "float", "float4": the OpenCL C type of a width; throws Unsupported for widths OpenCL C lacks.
std::string vector_type(int width);

}  // namespace volperf::bench
