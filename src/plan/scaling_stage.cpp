// Step 2 with fewer than three measured GPUs: scale the nearest measured device by bandwidth.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "plan/gpu_stage.hpp"
#include "plan/measured.hpp"
#include "plan/subset.hpp"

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

// Imported cross-GPU timings (every external source), GPUs only.
model::Dataset imported_gpus(const store::Database& db) {
  const auto all = model::load_dataset(db, {.source = std::nullopt, .device_type = "gpu", .image_pixels = std::nullopt});
  return subset(all, [](const model::Device&, const model::Workload& w) { return w.source != "collected"; });
}

void add_proxy(const store::Database& db, CvCache& cache, GpuStage& s) {
  const auto external = imported_gpus(db);
  if (external.devices.size() < std::size_t(min_model_gpus)) {
    s.warnings.push_back("no proxy error band: no imported cross-GPU timings (e.g. 'volperf import --format aiwc "
                         "--devices db/external/aiwc/aiwc-devices.csv --timings db/external/aiwc/aiwc-kernel-times.csv')");
    return;
  }
  const auto cv = cache.get("naive-ratio", external, model::Scheme::Logo, "external-gpu");
  s.band = ErrorBand(cv.log_errors);
  ErrorSource e;
  e.kind = "proxy";
  e.model = "naive-ratio";
  e.data = "imported cross-GPU timings (not ray casting)";
  e.devices = external.devices.size();
  e.timings = cv.rows;
  e.errors = cv.log_errors.size();
  e.median_rel_error = cv.median_rel_error;
  e.from_cache = cv.from_cache;
  e.cv_ms = cv.cv_ms;
  e.description = "proxy: the naive bandwidth-ratio model's leave-one-GPU-out errors on " +
                  std::to_string(e.devices) + " imported GPUs (" + std::to_string(e.timings) +
                  " timings of other kernels), not on ray casting";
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
    s.uses_size_fit = s.uses_size_fit || t->second.fitted;
  }
  if (anchors.empty())
    throw Error(ErrorKind::Input, db.path() +
                                      ": no measured device has a bandwidth to scale by; run 'volperf collect' "
                                      "with its micro-benchmarks (not --no-bench)");
  add_proxy(db, cache, s);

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
