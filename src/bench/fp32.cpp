// FP32 throughput: independent chains of dependent multiply-adds (see kernels/bench_fp32.cl).
#include "bench/benchmark.hpp"
#include "bench/inputs.hpp"
#include "bench/verify.hpp"

namespace volperf::bench {
namespace {

// An FMA has ~4 cycles latency and a core has two FMA pipes, so a thread needs at least 8 chains in
// flight; 16 (measured a little faster than 8 or 12 on PoCL/AVX-512) still fit the 32 vector registers.
// A GPU hides latency with other threads instead; its best row is then a narrow width.
constexpr int chains = 16;
constexpr int iterations = 1024;
constexpr float multiplier = 1.0f, addend = 1.0f;

class Fp32Benchmark final : public Benchmark {
 public:
  explicit Fp32Benchmark(int width) : width_(width) {}
  std::string metric() const override { return "fp32_mad"; }
  int width() const override { return width_; }
  std::string unit() const override { return "GFLOPS"; }

  void prepare(device::Session& session, const Settings& settings) override {
    const std::string options = "-DVEC=" + vector_type(width_) + " -DWIDTH=" + std::to_string(width_) +
                                " -DFP32_CHAINS=" + std::to_string(chains);
    kernel_ = cl::Kernel(session.program({"kernels/bench_fp32.cl"}, options), "fp32_mad");
    const auto& info = session.info();
    const std::size_t local = std::min<std::size_t>(64, kernel_.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(session.device()));
    // Enough work-items to fill every compute unit several times over.
    const std::size_t per_unit = info.type == device::DeviceType::Gpu ? 4096 : 1024;
    items_ = std::max<std::size_t>(1, info.compute_units) * per_unit / local * local;
    global_ = cl::NDRange(items_);
    local_ = cl::NDRange(local);
    const std::size_t floats = items_ * chains * std::size_t(width_);
    seeds_ = random_counters(floats, settings.seed ^ 0xf32f32f32ULL);
    seeds_buffer_ = cl::Buffer(session.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, floats * sizeof(float),
                               seeds_.data());
    out_ = cl::Buffer(session.context(), CL_MEM_READ_WRITE, floats * sizeof(float));
    if (settings.fault == Fault::CorruptInput) {
      const float wrong = seeds_[floats / 2] + 1.0f;
      session.queue().enqueueWriteBuffer(seeds_buffer_, CL_TRUE, floats / 2 * sizeof(float), sizeof wrong, &wrong);
    }
    kernel_.setArg(0, seeds_buffer_);
    kernel_.setArg(1, out_);
    kernel_.setArg(2, multiplier);
    kernel_.setArg(3, addend);
    kernel_.setArg(4, iterations);
  }

  Work work() const override {
    return {0, std::uint64_t(items_) * chains * iterations * 2 * std::uint64_t(width_)};
  }

  cl::Event launch(cl::CommandQueue& queue) override {
    cl::Event event;
    queue.enqueueNDRangeKernel(kernel_, cl::NullRange, global_, local_, nullptr, &event);
    return event;
  }

  std::string verify(cl::CommandQueue& queue) override {
    MappedFloats out(queue, out_, seeds_.size());
    // x -> x * 1 + 1, `iterations` times, is exact for integers below 2^24.
    return check_elements(out.data(), seeds_.size(),
                          [&](std::size_t i) { return seeds_[i] + float(iterations) * addend; });
  }

  double value(double seconds) const override { return double(work().flops) / seconds * 1e-9; }

 private:
  int width_;
  cl::Kernel kernel_;
  std::size_t items_ = 0;
  cl::NDRange global_, local_;
  std::vector<float> seeds_;
  cl::Buffer seeds_buffer_, out_;
};

}  // namespace

void add_fp32_benchmarks(BenchmarkTable& table, const Settings& settings) {
  for (int width : settings.widths) table.push_back(std::make_unique<Fp32Benchmark>(width));
}

}  // namespace volperf::bench
