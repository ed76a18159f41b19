// Step 2 with fewer than three measured GPUs: scale the nearest measured device by bandwidth.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "plan/gpu_stage.hpp"
#include "plan/measured.hpp"
#include "plan/size_stage.hpp"
#include "plan/subset.hpp"
#include "plan/transfer_errors.hpp"

namespace volperf::plan {
namespace {

struct Anchor {
  std::string name, type;
  double ms, bandwidth;
  bool measured_bandwidth;
};

std::string fixed1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// The error of the scaling this plan performs, measured on imported timings by the same rule: CPU to
// GPU when only CPUs were measured (every imported CPU scaled to every imported GPU by bandwidth), GPU
// to GPU otherwise (the naive bandwidth-ratio model leaving out one GPU at a time).
void add_proxy(const store::Database& db, CvCache& cache, GpuStage& s, bool from_cpu) {
  const auto external = imported_timings(db, from_cpu);
  const std::size_t gpus = count_device_type(external, "gpu"), cpus = count_device_type(external, "cpu");
  const char* import_hint = " (e.g. 'volperf import --format aiwc --devices db/external/aiwc/aiwc-devices.csv "
                            "--timings db/external/aiwc/aiwc-kernel-times.csv')";
  if (gpus < std::size_t(min_model_gpus) || (from_cpu && cpus == 0)) {
    s.warnings.push_back(std::string(from_cpu ? "no CPU-to-GPU error band: no imported timings of both CPUs and GPUs"
                                              : "no proxy error band: no imported cross-GPU timings") +
                         import_hint + "; no confidence can be given");
    return;
  }
  ErrorSource e;
  e.kind = "proxy";
  e.devices = external.devices.size();
  if (from_cpu) {
    const TransferErrors t = cpu_to_gpu_errors(external);
    s.band = ErrorBand(t.log_errors);
    e.transfer = "cpu-to-gpu";
    e.model = "bandwidth-ratio";
    e.data = "imported CPU and GPU timings (not ray casting)";
    e.timings = e.errors = t.log_errors.size();
    e.median_rel_error = s.band.median_relative_error();
    e.coverage_80 = t.coverage_80;
    e.description = "CPU to GPU: the bandwidth-ratio rule's errors scaling each of " + std::to_string(t.cpus) +
                    " imported CPUs to each of " + std::to_string(t.gpus) + " imported GPUs (" +
                    std::to_string(e.errors) + " pairs of other kernels), not on ray casting; widened x" +
                    format_factor(t.widening) + " about their median so that leaving one CPU out covers 80 % (raw: " +
                    (std::isfinite(t.coverage_80_unwidened) ? std::to_string(int(std::lround(100 * t.coverage_80_unwidened))) : "-") + " %; coverage_80 is that check "
                    "with the widening chosen without the CPU checked)";
  } else {
    const auto cv = cache.get("naive-ratio", external, model::Scheme::UnseenGpu, "external-gpu");
    s.band = ErrorBand(cv.log_errors);
    e.transfer = "gpu-to-gpu";
    e.model = "naive-ratio";
    e.data = "imported cross-GPU timings (not ray casting)";
    e.timings = cv.rows;
    e.errors = cv.log_errors.size();
    e.median_rel_error = cv.median_rel_error;
    e.coverage_80 = cv.coverage_80;
    e.from_cache = cv.from_cache;
    e.cv_ms = cv.cv_ms;
    e.description = "GPU to GPU: the naive bandwidth-ratio model's leave-one-GPU-out errors on " + std::to_string(gpus) +
                    " imported GPUs (" + std::to_string(e.timings) + " timings of other kernels), not on ray casting";
  }
  s.sources.push_back(e);
}

}  // namespace

GpuStage scaling_stage(const store::Database& db, CvCache& cache, const model::Dataset& collected,
                       const TimesByKey& times) {
  GpuStage s;
  s.method = s.model = "bandwidth-scaling";
  std::vector<Anchor> anchors;
  bool any_gpu = false;
  for (const auto& d : collected.devices) {
    const auto t = times.find(d.key);
    const double bw = scaling_bandwidth(d);
    if (t == times.end() || !(t->second.ms > 0) || !(bw > 0)) continue;
    anchors.push_back({d.name, d.device_type, t->second.ms, bw, d.measured_bandwidth_gbs > 0});
    any_gpu = any_gpu || d.device_type == "gpu";
    s.uses_volume_fit = s.uses_volume_fit || t->second.fitted;
  }
  if (anchors.empty())
    throw Error(ErrorKind::Input, db.path() +
                                      ": no measured device has a bandwidth to scale by; run 'volperf collect' "
                                      "with its micro-benchmarks (not --no-bench)");
  add_proxy(db, cache, s, !any_gpu);

  auto shared = std::make_shared<std::vector<Anchor>>(std::move(anchors));
  s.predict = [shared, any_gpu](const CatalogGpu& gpu) {
    const Anchor* best = nullptr;
    double gap = std::numeric_limits<double>::infinity();
    for (const auto& a : *shared) {
      if (any_gpu && a.type != "gpu") continue;  // a GPU anchor over a CPU one, whatever the bandwidth
      const double g = std::fabs(std::log(a.bandwidth / gpu.bandwidth_gbs));
      if (g < gap) gap = g, best = &a;
    }
    GpuPrediction p;
    p.ms = best->ms * best->bandwidth / gpu.bandwidth_gbs;
    const std::string bw = fixed1(best->bandwidth) + " GB/s " + (best->measured_bandwidth ? "measured" : "vendor");
    p.detail = best->name + " (" + best->type + ") x " + bw + " / " + fixed1(gpu.bandwidth_gbs) + " GB/s";
    p.extrapolation.push_back("scaled from one measured " + best->type + " by the bandwidth ratio " +
                              fixed1(gpu.bandwidth_gbs / best->bandwidth) + "x");
    return p;
  };
  return s;
}

}  // namespace volperf::plan
