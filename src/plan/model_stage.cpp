// Step 2 with three or more measured GPUs: a registry model trained on their ray-caster timings.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <cmath>
#include <memory>
#include <numeric>
#include <set>
#include <stdexcept>

#include "core/error.hpp"
#include "core/stats.hpp"
#include "model/features.hpp"
#include "plan/gpu_stage.hpp"
#include "plan/measured.hpp"

namespace volperf::plan {
namespace {

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  bool known() const { return lo <= hi; }
};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v >= 100 ? "%.0f" : "%.3g", v);
  return buf;
}

struct Ranges {
  Range bandwidth, compute;
  std::set<std::string> vendors;

  std::vector<std::string> outside(const model::Device& d) const {
    std::vector<std::string> out;
    auto check = [&](const Range& r, double v, const std::string& what, const std::string& unit) {
      if (r.known() && std::isfinite(v) && (v < r.lo || v > r.hi))
        out.push_back(what + " " + num(v) + unit + " outside the measured GPUs' " + num(r.lo) + " to " + num(r.hi) + unit);
    };
    check(bandwidth, d.vendor_bandwidth_gbs, "bandwidth", " GB/s");
    check(compute, d.stream_processors * d.clock_mhz / 1e6, "cores x clock", " x 1e6 MHz");
    if (!vendors.count(d.vendor)) out.push_back("no measured " + d.vendor + " GPU");
    return out;
  }
};

}  // namespace

ModelScore score_of(const CrossValidated& cv) {
  return {cv.model, cv.median_rel_error, cv.predicted, cv.rows, cv.from_cache};
}

const CrossValidated* best_of(const std::vector<CrossValidated>& cvs) {
  const CrossValidated* best = nullptr;
  for (const auto& cv : cvs) {
    if (!std::isfinite(cv.median_rel_error) || double(cv.predicted) < 0.9 * double(cv.rows)) continue;
    if (!best || cv.median_rel_error < best->median_rel_error) best = &cv;
  }
  return best;
}

ErrorSource error_source(const CrossValidated& cv, const std::string& kind, const std::string& transfer,
                         const std::string& data, std::size_t devices) {
  ErrorSource e;
  e.kind = kind;
  e.transfer = transfer;
  e.coverage_80 = cv.coverage_80;
  e.model = cv.model;
  e.data = data;
  e.devices = devices;
  e.timings = cv.rows;
  e.errors = cv.log_errors.size();
  e.median_rel_error = cv.median_rel_error;
  e.from_cache = cv.from_cache;
  e.cv_ms = cv.cv_ms;
  return e;
}

const std::vector<std::string>& model_candidates() {
  static const std::vector<std::string> names = {"nearest-gpu", "loglog-unseen-gpu", "pooled-loglog",
                                                 "thesis-unseen-gpu", "naive-ratio"};
  return names;
}

GpuStage model_stage(CvCache& cache, const model::Dataset& gpus, const TimesByKey& times,
                     const model::Workload& request, int known, const std::optional<std::string>& forced) {
  GpuStage s;
  s.method = "model";
  std::vector<CrossValidated> cvs;
  for (const auto& name : forced ? std::vector<std::string>{*forced} : model_candidates()) {
    cvs.push_back(cache.get(name, gpus, model::Scheme::UnseenGpu, "raycast-gpu"));
    s.candidates.push_back(score_of(cvs.back()));
  }
  const CrossValidated* best = forced ? &cvs.front() : best_of(cvs);
  const std::string gpu_count = std::to_string(gpus.devices.size()) + " measured GPUs";
  if (forced && best->log_errors.empty())
    throw Error(ErrorKind::Input, "model '" + *forced + "' predicts none of the held-out timings of the " + gpu_count);
  if (!best) {  // e.g. GPUs without vendor figures: the caller falls back to bandwidth scaling
    s.warnings.push_back("no planner model predicts 90 % of the held-out timings of the " + gpu_count +
                         "; scaling by bandwidth instead");
    return s;
  }
  s.model = best->model;
  s.validated = true;
  s.band = ErrorBand(best->log_errors);
  ErrorSource e = error_source(*best, "cv", "gpu-to-gpu", "collected ray-caster timings of the measured GPUs",
                               gpus.devices.size());
  e.description = best->model + " held out one of " + std::to_string(e.devices) + " measured GPUs at a time: " +
                  std::to_string(e.errors) + " ray-caster predictions";
  s.sources.push_back(e);

  // Training data with the requested volume on every GPU: measured where collected, else step 1's time.
  auto data = std::make_shared<model::Dataset>(gpus);
  int w = known >= 0 ? data->find_workload(request.name, "collected") : -1;
  if (w < 0) {
    w = int(data->workloads.size());
    data->workloads.push_back(request);
  }
  std::set<int> have;
  for (const auto& o : data->rows)
    if (o.workload == w) have.insert(o.device);
  for (std::size_t d = 0; d < data->devices.size(); ++d) {
    const auto t = times.find(data->devices[d].key);
    if (have.count(int(d)) || t == times.end() || !(t->second.ms > 0)) continue;
    data->rows.push_back({int(d), w, t->second.ms, {}});
    s.uses_volume_fit = true;
  }
  std::shared_ptr<model::Model> fitted = model::make_model(s.model);
  std::vector<std::size_t> all(data->rows.size());
  std::iota(all.begin(), all.end(), 0);
  fitted->fit(*data, all, {model::Scheme::UnseenGpu});

  // Catalog GPUs have vendor bandwidth only; give them the measured share the measured GPUs achieve.
  std::vector<double> efficiency;
  Ranges ranges;
  for (const auto& d : data->devices) {
    if (d.measured_bandwidth_gbs > 0 && d.vendor_bandwidth_gbs > 0)
      efficiency.push_back(d.measured_bandwidth_gbs / d.vendor_bandwidth_gbs);
    ranges.bandwidth.add(d.vendor_bandwidth_gbs);
    ranges.compute.add(d.stream_processors * d.clock_mhz / 1e6);
    ranges.vendors.insert(d.vendor);
  }
  const double share = efficiency.empty() ? model::missing : stats::median(efficiency);
  const std::string name = s.model;
  s.predict = [fitted, data, w, share, ranges, name](const CatalogGpu& gpu) {
    const model::Device device = as_device(gpu, share);
    GpuPrediction p;
    p.ms = fitted->predict_ms(device, data->workloads[std::size_t(w)]);
    p.detail = name + " on " + std::to_string(data->devices.size()) + " measured GPUs";
    p.extrapolation = ranges.outside(device);
    return p;
  };
  return s;
}

}  // namespace volperf::plan
