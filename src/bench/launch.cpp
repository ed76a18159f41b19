// Launch latency: enqueue to completion of a kernel that only stores a token.
#include "bench/benchmark.hpp"

namespace volperf::bench {
namespace {

class LaunchBenchmark final : public Benchmark {
 public:
  explicit LaunchBenchmark(Clock clock) : clock_(clock) {}
  std::string metric() const override {
    return clock_ == Clock::Host ? "launch_latency" : "launch_latency_event";
  }
  int width() const override { return 1; }
  std::string unit() const override { return "us"; }
  Clock clock() const override { return clock_; }

  void prepare(device::Session& session, const Settings& settings) override {
    if (clock_ == Clock::QueuedToEnd && !session.profiling())
      throw Unsupported("the device's queues have no profiling, so there are no event timestamps");
    kernel_ = cl::Kernel(session.program({"kernels/bench_launch.cl"}), "launch_token");
    out_ = cl::Buffer(session.context(), CL_MEM_READ_WRITE, sizeof(cl_uint));
    kernel_.setArg(0, out_);
    corrupt_ = settings.fault == Fault::CorruptInput;
  }

  Work work() const override { return {sizeof(cl_uint), 0}; }

  // A new token per launch, so the check proves the last launch ran, not just the first.
  cl::Event launch(cl::CommandQueue& queue) override {
    ++token_;
    kernel_.setArg(1, cl_uint(token_ + (corrupt_ ? 1 : 0)));
    cl::Event event;
    queue.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(1), cl::NDRange(1), nullptr, &event);
    return event;
  }

  std::string verify(cl::CommandQueue& queue) override {
    cl_uint got = 0;
    queue.enqueueReadBuffer(out_, CL_TRUE, 0, sizeof got, &got);
    if (got == token_) return "";
    return "wrong result: the kernel stored token " + std::to_string(got) + ", expected " + std::to_string(token_);
  }

  double value(double seconds) const override { return seconds * 1e6; }

 private:
  Clock clock_;
  cl::Kernel kernel_;
  cl::Buffer out_;
  cl_uint token_ = 0x1000;
  bool corrupt_ = false;
};

}  // namespace

void add_launch_benchmarks(BenchmarkTable& table) {
  table.push_back(std::make_unique<LaunchBenchmark>(Clock::Host));
  table.push_back(std::make_unique<LaunchBenchmark>(Clock::QueuedToEnd));
}

}  // namespace volperf::bench
