// Step 2 when only CPUs were measured: a registry model that learns from imported timings how a kernel's
// GPU times follow from its CPU times, given the ray caster's CPU time of the requested volume. Chosen,
// and its interval taken, by the transfer cross-validation of `report transfer --from cpu --to gpu`: each
// imported workload's GPU timings held out, its CPU timings kept, which is the situation of the plan.
// On AIWC the power law in bandwidth (pooled-loglog-bw) misses by a median 76 % there, the bandwidth ratio
// (naive-ratio) by ~800 %.
#include <algorithm>
#include <cmath>
#include <memory>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "core/stats.hpp"
#include "core/util.hpp"
#include "model/selection.hpp"
#include "model/validate.hpp"
#include "plan/gpu_stage.hpp"
#include "plan/measured.hpp"
#include "plan/size_stage.hpp"
#include "plan/subset.hpp"

namespace volperf::plan {
namespace {

model::FitContext cpu_to_gpu() {
  model::FitContext c{model::Scheme::Transfer};
  c.from_type = "cpu", c.to_type = "gpu";
  return c;
}

// The imported suites a transfer can be learned on and tested on: two or more CPUs and min_model_gpus GPUs.
std::vector<std::string> transfer_suites(const model::Dataset& external) {
  std::map<std::string, std::set<int>> cpus, gpus;
  for (const auto& o : external.rows) {
    const auto& source = external.workloads[std::size_t(o.workload)].source;
    (external.devices[std::size_t(o.device)].device_type == "cpu" ? cpus : gpus)[source].insert(o.device);
  }
  std::vector<std::string> out;
  for (const auto& [source, c] : cpus)
    if (c.size() >= 2 && gpus[source].size() >= std::size_t(min_model_gpus)) out.push_back(source);
  return out;
}

// The chosen model's errors predicting each suite's GPU timings from a fit on the others' and that suite's
// CPU timings only (model::cross_suite), each direction thinned to the same number of evenly spaced
// quantiles so that no suite's size decides the band; one error source per direction.
ErrorBand cross_suite_band(const model::Dataset& external, const std::vector<std::string>& suites,
                           const std::string& model_name, std::vector<ErrorSource>& sources) {
  std::vector<std::vector<double>> per;
  for (const auto& train : suites)
    for (const auto& test : suites) {
      if (train == test) continue;
      const auto v = model::cross_suite(model_name, external, train, test, cpu_to_gpu());
      std::vector<double> predicted, measured;
      for (const auto& p : v.predictions) predicted.push_back(p.predicted_ms), measured.push_back(p.measured_ms);
      auto errors = model::log_errors(predicted, measured);
      std::sort(errors.begin(), errors.end());
      ErrorSource e;
      e.kind = "transfer-cross-suite";
      e.transfer = "cpu-to-gpu";
      e.model = model_name;
      e.data = "learned on " + train + ", tested on " + test;
      e.description = "CPU to GPU across suites: " + model_name + " learned on " + train + " (and " + test +
                      "'s CPU timings only), predicting " + test + "'s " + std::to_string(v.summary.rows) +
                      " GPU timings, none seen (other kernels, not ray casting)";
      e.timings = v.summary.rows;
      e.errors = errors.size();
      e.median_rel_error = v.summary.median_rel_error;
      e.coverage_80 = v.summary.coverage_80;
      e.cv_ms = v.summary.fit_ms;
      sources.push_back(e);
      if (!errors.empty()) per.push_back(std::move(errors));
    }
  std::size_t n = std::numeric_limits<std::size_t>::max();
  for (const auto& e : per) n = std::min(n, e.size());
  std::vector<double> balanced;
  for (const auto& e : per)
    for (std::size_t i = 0; i < n; ++i) balanced.push_back(stats::quantile(e, (double(i) + 0.5) / double(n)));
  ErrorBand band(std::move(balanced));
  // The band itself first: what the interval is made of, every direction alike.
  ErrorSource pooled;
  pooled.kind = "transfer-cross-suite";
  pooled.transfer = "cpu-to-gpu";
  pooled.model = model_name;
  pooled.data = "across suites, both ways: " + util::join(suites, ", ");
  pooled.description = "CPU to GPU across suites (the interval): " + model_name + "'s errors learning on one imported " +
                       "suite and predicting another's GPU timings, " + std::to_string(per.size()) + " directions of " +
                       std::to_string(n) + " evenly spaced quantiles each";
  pooled.errors = band.size();
  pooled.median_rel_error = band.median_relative_error();
  sources.insert(sources.end() - std::ptrdiff_t(per.size()), pooled);
  return band;
}

}  // namespace

const std::vector<std::string>& transfer_candidates() {
  // Forms whose only device figure is bandwidth: the catalog reaches far beyond the imported GPUs (on
  // AIWC 208-512 GB/s, NVIDIA and AMD of 2013-2017), and a form free to choose clock, core or vendor terms
  // (pooled-loglog-size, 45 % in report transfer) ranked an Arc B580 above an H100 there. Its in-range
  // error is no measure of that.
  static const std::vector<std::string> names = {"pooled-loglog-bw", "naive-ratio"};
  return names;
}

GpuStage transfer_stage(const store::Database& db, CvCache& cache, const model::Dataset& collected,
                        const TimesByKey& times, const model::Workload& request) {
  GpuStage s;
  s.method = "cpu-to-gpu-transfer";
  const auto external = imported_timings(db, true);
  const std::size_t cpus = count_device_type(external, "cpu"), gpus = count_device_type(external, "gpu");
  if (cpus < 2 || gpus < std::size_t(min_model_gpus)) return s;  // the caller scales by bandwidth

  // The training data: the imported timings, and each measured CPU with the requested volume's time.
  auto data = std::make_shared<model::Dataset>(external);
  const int w = int(data->workloads.size());
  data->workloads.push_back(request);
  std::size_t anchors = 0;
  for (const auto& d : collected.devices) {
    const auto t = times.find(d.key);
    if (d.device_type != "cpu" || t == times.end() || !(t->second.ms > 0)) continue;
    model::Device cpu = d;
    // OpenCL reports no vendor bandwidth for a CPU, where the imported CPUs carry their data sheets':
    // the measured one stands in.
    if (!(cpu.vendor_bandwidth_gbs > 0)) cpu.vendor_bandwidth_gbs = cpu.measured_bandwidth_gbs;
    data->devices.push_back(cpu);
    data->rows.push_back({int(data->devices.size() - 1), w, t->second.ms, {}});
    s.uses_volume_fit = s.uses_volume_fit || t->second.fitted;
    ++anchors;
  }
  if (anchors == 0) return s;  // nothing to transfer: no cross-validation is run

  const model::FitContext context = cpu_to_gpu();
  std::vector<CrossValidated> cvs;
  for (const auto& name : transfer_candidates()) {
    cvs.push_back(cache.get(name, external, context, "external-transfer"));
    s.candidates.push_back(score_of(cvs.back()));
  }
  const CrossValidated* best = best_of(cvs);
  if (!best || best->log_errors.empty()) {
    s.warnings.push_back("no model predicts 90 % of the imported GPU timings from CPU timings; scaling by bandwidth instead");
    return s;
  }

  std::shared_ptr<model::Model> fitted = model::make_model(best->model);
  std::vector<std::size_t> all(data->rows.size());
  std::iota(all.begin(), all.end(), 0);
  fitted->fit(*data, all, context);

  s.model = best->model;
  s.validated = false;  // measured on other kernels' transfers, not on ray casting
  // The ray caster belongs to no imported suite: where two suites are imported, the band is the error of
  // learning on one and predicting the other, both ways; with one, the within-suite transfer error (the
  // ray caster's case is then not measured, and the plan says so).
  const auto suites = transfer_suites(external);
  if (suites.size() >= 2) {
    s.band = cross_suite_band(external, suites, best->model, s.sources);
  } else {
    s.band = ErrorBand(best->log_errors);
    s.warnings.push_back("the CPU-to-GPU interval is " + best->model + "'s error within one imported suite; the ray "
                         "caster belongs to none, and across suites the error is larger (import a second suite, "
                         "db/external/blender279, to have it measured)");
  }
  ErrorSource e = error_source(*best, "transfer-cv", "cpu-to-gpu", "imported CPU and GPU timings (not ray casting)",
                               external.devices.size());
  e.description = "CPU to GPU: " + best->model + " trained on " + std::to_string(cpus) + " imported CPUs and " +
                  std::to_string(gpus) + " GPUs, each imported workload's GPU timings held out in turn (" +
                  std::to_string(e.errors) + " predictions of other kernels, not of ray casting)" +
                  (suites.size() >= 2 ? "; it chose the model, the cross-suite errors make the interval" : "");
  // The interval's own errors first (plan's first line quotes the first): cross-suite where measured.
  if (suites.size() >= 2) s.sources.push_back(e);
  else s.sources.insert(s.sources.begin(), e);

  double lo = INFINITY, hi = 0;
  for (const auto& d : external.devices)
    if (d.device_type == "gpu" && d.vendor_bandwidth_gbs > 0)
      lo = std::min(lo, d.vendor_bandwidth_gbs), hi = std::max(hi, d.vendor_bandwidth_gbs);
  const std::string name = s.model;
  s.predict = [fitted, data, w, name, anchors, lo, hi](const CatalogGpu& gpu) {
    GpuPrediction p;
    p.ms = fitted->predict_ms(as_device(gpu), data->workloads[std::size_t(w)]);
    p.detail = name + " from " + std::to_string(anchors) + " measured CPU(s) and the imported CPU-to-GPU timings";
    p.extrapolation.push_back("transferred from measured CPUs (no GPU measured)");
    const double bw = gpu.bandwidth_gbs;
    if (lo <= hi && bw > 0 && (bw < lo || bw > hi)) {
      p.extrapolation_factor = bw > hi ? bw / hi : lo / bw;
      p.extrapolation.push_back("bandwidth " + std::to_string(std::lround(bw)) + " GB/s outside the imported GPUs' " +
                                std::to_string(std::lround(lo)) + " to " + std::to_string(std::lround(hi)) +
                                " GB/s (interval widened x" + format_factor(std::cbrt(p.extrapolation_factor)) + " each side)");
    }
    return p;
  };
  return s;
}

}  // namespace volperf::plan
