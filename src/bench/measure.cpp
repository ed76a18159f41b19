// Warm-up, a batch calibrated to the time budget, verification and the summary of one benchmark.
#include <chrono>
#include <cmath>

#include "bench/benchmark.hpp"
#include "core/error.hpp"
#include "core/stats.hpp"

namespace volperf::bench {

void set_ok(BenchResult& r, std::vector<double> samples) {
  const auto summary = stats::summarize(samples);
  r.status = "ok";
  r.value = summary.median;
  r.min = summary.min;
  r.max = summary.max;
  r.mad = summary.mad;
  r.cv = summary.cv;
  r.n = summary.n;
  r.samples = std::move(samples);
}
namespace {

struct Launch {
  double host_s = 0, clock_s = 0;  // clock_s: what the benchmark's clock says
};

Launch time_launch(Benchmark& b, cl::CommandQueue& queue, bool device_clock) {
  const auto t0 = std::chrono::steady_clock::now();
  cl::Event event = b.launch(queue);
  event.wait();
  const auto t1 = std::chrono::steady_clock::now();
  Launch l;
  l.host_s = std::chrono::duration<double>(t1 - t0).count();
  l.clock_s = l.host_s;
  if (device_clock && b.clock() == Clock::QueuedToEnd)
    l.clock_s = double(event.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                       event.getProfilingInfo<CL_PROFILING_COMMAND_QUEUED>()) * 1e-9;
  else if (device_clock)
    l.clock_s = device::event_seconds(event);
  return l;
}

void run_batch(Benchmark& b, device::Session& session, const Settings& s, BenchResult& r) {
  b.prepare(session, s);
  const Work work = b.work();
  if (work.bytes) r.bytes_per_launch = work.bytes;
  if (work.flops) r.flops_per_launch = work.flops;
  const bool device_clock = r.timer == "device";
  auto& queue = session.queue();
  // Warm-up runs the lazy kernel compilation and first-touch page faults out of the timed batch,
  // and tells how many launches fit the budget.
  double host_s = 0;
  for (int i = 0; i < s.warmup; ++i) host_s = time_launch(b, queue, device_clock).host_s;
  const double wanted = std::ceil(s.budget_s / std::max(host_s, 1e-7));
  const int n = int(std::clamp(wanted, double(s.min_samples), double(s.max_samples)));
  std::vector<double> values;
  values.reserve(std::size_t(n));
  for (int i = 0; i < n; ++i) {
    const double seconds = time_launch(b, queue, device_clock).clock_s;
    if (!(seconds > 0) || !std::isfinite(seconds)) {
      r.status = "failed";
      r.reason = "the " + r.timer + " timer gave a launch a duration of " + std::to_string(seconds) + " s";
      return;
    }
    values.push_back(b.value(seconds));
  }
  if (std::string wrong = b.verify(queue); !wrong.empty()) {
    r.status = "failed";  // a wrong result is never reported as a number
    r.reason = wrong;
    return;
  }
  set_ok(r, std::move(values));
}

}  // namespace

BenchResult measure(Benchmark& b, device::Session& session, const Settings& s) {
  BenchResult r;
  r.metric = b.metric();
  r.width = b.width();
  r.unit = b.unit();
  const bool device_clock =
      session.profiling() && (b.clock() == Clock::Kernel || b.clock() == Clock::QueuedToEnd);
  r.timer = device_clock ? "device" : "host";
  const auto start = std::chrono::steady_clock::now();
  try {
    run_batch(b, session, s, r);
  } catch (const Unsupported& e) {
    r.status = "unsupported";
    r.reason = e.what();
  } catch (const cl::Error& e) {
    r.status = "failed";
    r.reason = std::string("OpenCL call ") + e.what() + " failed: " + device::cl_error_name(e.err());
  } catch (const std::exception& e) {  // build failures (volperf::Error), host allocation failures
    r.status = "failed";
    r.reason = e.what();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

Settings resolve(const BenchOptions& o) {
  Settings s;
  s.quick = o.quick;
  s.widths = !o.widths.empty() ? o.widths : o.quick ? std::vector<int>{1, 4, 16} : std::vector<int>{1, 2, 4, 8, 16};
  s.array_bytes = o.array_bytes ? o.array_bytes : (o.quick ? 128ull : 256ull) << 20;
  s.budget_s = o.budget_s > 0 ? o.budget_s : o.quick ? 0.04 : 0.25;
  s.warmup = o.warmup > 0 ? o.warmup : 2;  // the first launch compiles; the last one calibrates
  s.min_samples = o.min_samples;
  s.max_samples = o.max_samples;
  s.seed = o.seed;
  s.fault = o.fault;
  if (s.min_samples < 1 || s.max_samples < s.min_samples)
    fail_usage("benchmark sample bounds must satisfy 1 <= min <= max (got " + std::to_string(s.min_samples) + ", " +
               std::to_string(s.max_samples) + ")");
  if (o.budget_s < 0) fail_usage("the benchmark time budget must not be negative");
  return s;
}

}  // namespace volperf::bench
