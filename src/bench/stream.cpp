// Bandwidth: copy, scale, add, triad and read over arrays far larger than a last-level cache.
// GB/s counts the bytes each launch reads plus the bytes it writes, at 1e9 bytes per GB.
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <exception>
#include <thread>

#include "bench/benchmark.hpp"
#include "bench/inputs.hpp"
#include "bench/verify.hpp"
#include "device/session.hpp"

namespace volperf::bench {
namespace {

constexpr int read_fetch = 16;       // vectors each work-item of stream_read sums
constexpr std::size_t read_local_max = 256;
constexpr float scale_factor = 0.375f;

std::string mib(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / 1048576.0);
  return text;
}

// The arrays every stream benchmark shares, filled once; the host recomputes inputs from a and b.
struct StreamData {
  std::size_t floats = 0;  // per array
  RandomFloats a, b;
  cl::Buffer da, db, dc, dsums;
  StreamData(std::size_t n, std::uint64_t seed) : floats(n), a(seed), b(seed ^ 0xb5b5b5b5b5b5b5b5ULL) {}
};

// Written through a mapping (zero-copy on host-memory devices) by all host threads: generating and
// first-touching hundreds of MiB is otherwise the slowest part of a quick run.
void fill(cl::CommandQueue& queue, const cl::Buffer& buffer, std::size_t count, const RandomFloats& values) {
  auto* p = static_cast<float*>(
      queue.enqueueMapBuffer(buffer, CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0, count * sizeof(float)));
  const std::size_t threads = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8);
  std::vector<std::thread> workers;
  for (std::size_t t = 0; t < threads; ++t)
    workers.emplace_back([=, &values] {
      for (std::size_t i = count * t / threads; i < count * (t + 1) / threads; ++i) p[i] = values[i];
    });
  for (auto& w : workers) w.join();
  queue.enqueueUnmapMemObject(buffer, p);
}

class StreamInputs {
 public:
  StreamData& get(device::Session& session, const Settings& settings) {
    if (error_) std::rethrow_exception(error_);
    if (!data_) {
      try {
        data_ = create(session, settings);
      } catch (...) {
        error_ = std::current_exception();  // one failed allocation answers for every stream benchmark
        throw;
      }
    }
    return *data_;
  }

 private:
  static std::unique_ptr<StreamData> create(device::Session& session, const Settings& s) {
    const auto& info = session.info();
    const std::uint64_t bytes = s.array_bytes;
    if (bytes > info.max_alloc_bytes)
      throw Unsupported("array of " + mib(bytes) + " exceeds CL_DEVICE_MAX_MEM_ALLOC_SIZE (" +
                        mib(info.max_alloc_bytes) + ")");
    if (3 * bytes > info.global_mem_bytes)
      throw Unsupported("three arrays of " + mib(bytes) + " exceed the device's global memory");
    // Whole read blocks at the widest vector, so every width and kernel covers the same floats.
    const std::size_t granule = 16 * read_fetch * read_local_max;
    const std::size_t floats = std::size_t(bytes / sizeof(float)) / granule * granule;
    if (floats == 0)
      throw Unsupported("array of " + std::to_string(bytes) + " bytes is below one read block (" +
                        std::to_string(granule * sizeof(float)) + " bytes)");
    auto d = std::make_unique<StreamData>(floats, s.seed);
    const std::size_t n = floats * sizeof(float);
    auto& ctx = session.context();
    d->da = cl::Buffer(ctx, CL_MEM_READ_ONLY, n);
    d->db = cl::Buffer(ctx, CL_MEM_READ_ONLY, n);
    d->dc = cl::Buffer(ctx, CL_MEM_READ_WRITE, n);  // first touched by the warm-up launches
    d->dsums = cl::Buffer(ctx, CL_MEM_READ_WRITE, n / read_fetch);
    auto& q = session.queue();
    fill(q, d->da, floats, d->a);
    fill(q, d->db, floats, d->b);
    if (s.fault == Fault::CorruptInput) {
      // The host's values stay clean: every kernel that reads element k must now disagree with them.
      const std::size_t k = floats / 2 + 5;
      const float wrong_a = d->a[k] + 1048576.0f, wrong_b = d->b[k] + 1048576.0f;
      q.enqueueWriteBuffer(d->da, CL_TRUE, k * sizeof(float), sizeof(float), &wrong_a);
      q.enqueueWriteBuffer(d->db, CL_TRUE, k * sizeof(float), sizeof(float), &wrong_b);
    }
    q.finish();
    return d;
  }

  std::unique_ptr<StreamData> data_;
  std::exception_ptr error_;
};

enum class Op { Copy, Scale, Add, Triad, Read };

struct OpInfo {
  Op op;
  const char* name;
  int arrays_read, arrays_written;
};
constexpr OpInfo ops[] = {
    {Op::Copy, "copy", 1, 1}, {Op::Scale, "scale", 1, 1}, {Op::Add, "add", 2, 1},
    {Op::Triad, "triad", 2, 1}, {Op::Read, "read", 1, 0},
};

class StreamBenchmark final : public Benchmark {
 public:
  StreamBenchmark(OpInfo op, int width, std::shared_ptr<StreamInputs> inputs)
      : op_(op), width_(width), inputs_(std::move(inputs)) {}

  std::string metric() const override { return std::string("bandwidth_") + op_.name; }
  int width() const override { return width_; }
  std::string unit() const override { return "GB/s"; }

  void prepare(device::Session& session, const Settings& settings) override {
    const std::string type = vector_type(width_);
    data_ = &inputs_->get(session, settings);
    const std::string options =
        "-DVEC=" + type + " -DWIDTH=" + std::to_string(width_) + " -DREAD_FETCH=" + std::to_string(read_fetch);
    kernel_ = cl::Kernel(session.program({"kernels/bench_stream.cl"}, options), ("stream_" + std::string(op_.name)).c_str());
    const std::size_t vectors = data_->floats / std::size_t(width_);
    int arg = 0;
    kernel_.setArg(arg++, data_->da);
    if (op_.op == Op::Add || op_.op == Op::Triad) kernel_.setArg(arg++, data_->db);
    kernel_.setArg(arg++, op_.op == Op::Read ? data_->dsums : data_->dc);
    if (op_.op == Op::Scale || op_.op == Op::Triad) kernel_.setArg(arg++, scale_factor);
    // Largest power of two the kernel allows, up to 256, so the block layout divides the array.
    const std::size_t allowed =
        std::min(kernel_.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(session.device()), read_local_max);
    local_size_ = 1;
    while (local_size_ * 2 <= allowed) local_size_ *= 2;
    global_ = cl::NDRange(op_.op == Op::Read ? vectors / read_fetch : vectors);
    local_ = cl::NDRange(local_size_);
    const std::uint64_t array = data_->floats * sizeof(float);
    bytes_ = array * std::uint64_t(op_.arrays_read + op_.arrays_written);
    if (op_.op == Op::Read) bytes_ += array / read_fetch / std::uint64_t(width_);  // one float per work-item
  }

  Work work() const override { return {bytes_, 0}; }

  cl::Event launch(cl::CommandQueue& queue) override {
    cl::Event event;
    queue.enqueueNDRangeKernel(kernel_, cl::NullRange, global_, local_, nullptr, &event);
    return event;
  }

  std::string verify(cl::CommandQueue& queue) override {
    const StreamData& d = *data_;
    if (op_.op == Op::Read) {
      const std::size_t items = d.floats / read_fetch / std::size_t(width_);
      MappedFloats sums(queue, d.dsums, items);
      return check_read_sums(d.a, sums.data(), items, std::size_t(width_), local_size_, read_fetch);
    }
    MappedFloats c(queue, d.dc, d.floats);
    const RandomFloats& a = d.a;
    const RandomFloats& b = d.b;
    switch (op_.op) {
      case Op::Copy: return check_elements(c.data(), d.floats, [&](std::size_t i) { return a[i]; });
      case Op::Scale: return check_elements(c.data(), d.floats, [&](std::size_t i) { return scale_factor * a[i]; });
      case Op::Add: return check_elements(c.data(), d.floats, [&](std::size_t i) { return a[i] + b[i]; });
      default:
        // A device may or may not fuse a + q * b into one FMA; both roundings are right. Fused first:
        // compilers contract by default (FP_CONTRACT is on in OpenCL C).
        return check_elements(
            c.data(), d.floats, [&](std::size_t i) { return std::fma(scale_factor, b[i], a[i]); },
            [&](std::size_t i) {
              const float product = scale_factor * b[i];
              return std::optional<float>(a[i] + product);
            });
    }
  }

  double value(double seconds) const override { return double(bytes_) / seconds * 1e-9; }

 private:
  OpInfo op_;
  int width_;
  std::shared_ptr<StreamInputs> inputs_;
  StreamData* data_ = nullptr;
  cl::Kernel kernel_;
  cl::NDRange global_, local_;
  std::size_t local_size_ = 0;
  std::uint64_t bytes_ = 0;
};

}  // namespace

void add_stream_benchmarks(BenchmarkTable& table, const Settings& settings) {
  auto inputs = std::make_shared<StreamInputs>();
  for (const auto& op : ops)
    for (int width : settings.widths) table.push_back(std::make_unique<StreamBenchmark>(op, width, inputs));
}

}  // namespace volperf::bench
