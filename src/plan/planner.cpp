#include "plan/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "core/util.hpp"
#include "plan/gpu_stage.hpp"
#include "plan/measured.hpp"
#include "plan/rows.hpp"
#include "plan/size_stage.hpp"
#include "plan/split_step.hpp"
#include "plan/subset.hpp"
#include "plan/work_stage.hpp"
#include "model/extrapolation.hpp"
#include "model/validate.hpp"
#include "store/volumes.hpp"
#include "store/work.hpp"

namespace volperf::plan {
namespace {

// The requested volume's index among the collected workloads (matched by content hash), or -1.
int find_collected(const store::Database& db, const model::Dataset& data, const std::optional<std::string>& hash) {
  if (!hash) return -1;
  const auto stored = store::find_volume_name(db, *hash);
  if (!stored) return -1;
  const std::string id = std::to_string(stored->first), name = stored->second;
  for (const auto& candidate : {name, name + "#" + id}) {
    const int w = data.find_workload(candidate, "collected");
    if (w >= 0) return w;
  }
  return -1;
}

// Why no time is predicted for a size no collected trend reaches, and what to collect: the accepted range is
// the collected sizes widened by max_size_extrapolation either way. Empty when the size is within it.
std::string far_size_reason(double bytes, double lo, double hi) {
  if (size_extrapolation(bytes, lo, hi) <= max_size_extrapolation) return "";
  const double nearest = bytes > hi ? bytes / max_size_extrapolation : bytes * max_size_extrapolation;
  return "its size " + format_size(bytes) + " is x" + format_factor(size_extrapolation(bytes, lo, hi)) +
         " outside the collected " + format_size(lo) + " to " + format_size(hi) + ", and plan extrapolates at most x" +
         format_factor(max_size_extrapolation) + " (this database answers " + format_size(lo / max_size_extrapolation) +
         " to " + format_size(hi * max_size_extrapolation) + "); to predict times, collect a volume " +
         (bytes > hi ? "of at least " : "of at most ") + format_size(nearest) +
         " (`volperf volumes generate`, then `volperf collect --volumes DIR`)";
}

model::Workload requested_workload(const PlanRequest& req, const model::Dataset& data, int known) {
  if (known >= 0) return data.workloads[std::size_t(known)];
  model::Workload w;
  w.name = "(requested volume)";
  w.family = "volume";
  w.source = "collected";
  w.bytes = req.shape.file_bytes;
  if (req.shape.dims) w.voxels = double((*req.shape.dims)[0]) * (*req.shape.dims)[1] * (*req.shape.dims)[2];
  w.fill = req.fill;
  if (req.work) set_estimated_work(w, *req.work);
  return w;
}

// Beyond the collected sizes: the volume step's error there, measured by predicting the collected volumes
// from smaller ones only (model/extrapolation.hpp; a size ladder has them at every ratio). Where at least
// min_interval_errors of those errors lie within a factor sqrt(8) of `factor` (one ladder step), they are the
// volume step's band and its error source; otherwise the caller widens by the rule, and the note says how far
// the validation reaches.
bool measured_extrapolation(CvCache& cache, const model::Dataset& data, VolumeStep& volume, double factor,
                            PlanResult& r) {
  const Extrapolated ex = cache.extrapolation(volume.model, data, volume.from_work ? "raycast-work" : "raycast-size");
  std::vector<double> near;
  double lo = INFINITY, hi = 0;
  for (std::size_t i : model::near_ratios(ex.ratios, factor, std::sqrt(8.0))) {
    near.push_back(ex.log_errors[i]);
    lo = std::min(lo, ex.ratios[i]), hi = std::max(hi, ex.ratios[i]);
  }
  if (near.size() < model::min_interval_errors) {
    r.basis.extrapolation_note = ex.ratios.empty()
        ? "no collected volume could be predicted from smaller ones, so the error of extrapolating is not measured"
        : "predicting collected volumes from smaller ones reaches x" +
              format_factor(*std::max_element(ex.ratios.begin(), ex.ratios.end())) + " (" +
              std::to_string(ex.ratios.size()) + " errors), not x" + format_factor(factor);
    return false;
  }
  const ErrorBand band(near);
  ErrorSource source = volume.source;
  source.kind = "extrapolation-cv";
  source.errors = near.size();
  source.median_rel_error = band.median_relative_error();
  source.coverage_80 = ex.coverage_80;
  source.from_cache = ex.from_cache;
  source.cv_ms = ex.cv_ms;
  const std::string ratios = format_factor(lo) == format_factor(hi) ? "x" + format_factor(lo)
                                                                       : "x" + format_factor(lo) + " to x" + format_factor(hi);
  source.description = volume.model + " fitted on collected volumes only, predicting larger collected ones " + ratios +
                       " their size (the request: x" + format_factor(factor) + "): " + std::to_string(near.size()) +
                       " held-out errors";
  volume.band = band;
  volume.source = source;
  volume.interval_kind = "extrapolation-cv";
  for (auto& e : r.basis.errors)
    if (e.transfer == "volume-to-volume") e = source;
  r.basis.extrapolation_note = "measured: " + source.description;
  r.warnings.push_back("the volume step extrapolates by x" + format_factor(factor) + " beyond the collected sizes; its "
                       "interval is the measured error of extrapolating that far (" + std::to_string(near.size()) +
                       " errors at " + ratios + ", median " +
                       std::to_string(int(std::round(100 * source.median_rel_error))) + " %), not a rule");
  return true;
}

// The measured devices the answer rests on, and how many are GPUs.
void list_measured(const model::Dataset& collected, PlanBasis& basis) {
  basis.measured_devices = collected.devices.size();
  for (const auto& dev : collected.devices) {
    basis.measured.push_back(dev.name + " (" + dev.device_type + ")");
    basis.measured_gpus += dev.device_type == "gpu";
  }
}

// The smallest and largest collected volume (bytes); (inf, 0) when none has a size.
std::pair<double, double> size_range(const model::Dataset& data) {
  double lo = INFINITY, hi = 0;
  for (const auto& w : data.workloads)
    if (w.bytes > 0) lo = std::min(lo, w.bytes), hi = std::max(hi, w.bytes);
  return {lo, hi};
}

}  // namespace

bool time_reaches(const store::Database& db, double file_bytes) {
  const auto [min_bytes, max_bytes] =
      size_range(model::load_dataset(db, {.source = "collected", .device_type = std::nullopt, .image_pixels = reference_pixels}));
  return max_bytes > 0 && far_size_reason(file_bytes, min_bytes, max_bytes).empty();
}

PlanResult plan(const store::Database& db, bool cache_writable, const std::vector<CatalogGpu>& catalog,
                const PlanRequest& req) {
  PlanResult r;
  r.request = req;
  r.need = memory_need(req.shape, req.width, req.height);
  CvCache cache(db, cache_writable);

  auto collected = model::load_dataset(db, {.source = "collected", .device_type = std::nullopt, .image_pixels = reference_pixels});
  if (collected.rows.empty())
    throw Error(ErrorKind::Input, db.path() + ": no ray-caster timings to plan from; run 'volperf collect' first");
  for (const auto& name : enrich_from_catalog(collected, catalog))
    r.warnings.push_back("measured GPU '" + name + "' has no vendor bandwidth and no catalog match");
  // The probe picks a layout per volume; a device whose volumes differ is fitted as one device all the same.
  for (const auto& [device, layouts] : store::collected_layouts(db)) {
    if (layouts.size() < 2) continue;
    std::string list;
    for (const auto& [layout, volumes] : layouts)
      list += (list.empty() ? "" : ", ") + layout + " for " + std::to_string(volumes) + " volume(s)";
    r.warnings.push_back("measured device '" + device + "' timed its volumes with " + std::to_string(layouts.size()) +
                         " kernel layouts (" + list + ", chosen per volume by the start-up probe); the models fit "
                         "them as one device, without a feature for the layout");
  }

  const int known = find_collected(db, collected, req.content_hash);
  const auto [min_bytes, max_bytes] = size_range(collected);
  // A size no collected trend reaches gets the memory answer, which needs no time model, and what to collect;
  // no model is fitted (or cached) for it.
  if (const std::string why = known < 0 ? far_size_reason(req.shape.file_bytes, min_bytes, max_bytes) : ""; !why.empty()) {
    r.basis.method = "memory-only";
    r.basis.note = "no time: " + why;
    r.basis.volume_basis = "none";
    r.basis.volume_basis_note = why;
    list_measured(collected, r.basis);
    r.basis.collected_pixels = model::common_collect_pixels(db);
    finish_memory_only(r, memory_rows(r.need, catalog, collected, device_limits(db)), why);
    return r;
  }
  model::Workload request = requested_workload(req, collected, known);
  r.basis.workload_measured = known >= 0;
  const double pixels = double(req.width) * req.height;
  // The image the work was estimated at (the collected one, so the rates are not asked to extrapolate).
  const scene::WorkEstimate* work = req.part_work.empty() ? (req.work ? &*req.work : nullptr) : &req.part_work.front().work;
  const double work_pixels = work && work->work.pixels > 0 ? std::round(work->work.pixels) : pixels;
  VolumeStep volume;
  if (known >= 0) {
    volume = volume_step_by_size(cache, collected, request, known);
    r.basis.volume_basis = "measured";
    r.basis.volume_basis_note = "the requested volume was collected";
  } else if (work) {
    const auto start = std::chrono::steady_clock::now();
    volume = req.part_work.empty()
                 ? volume_step_by_work(cache, collected, request, work_pixels / reference_pixels)
                 : split_volume_step(cache, collected, req.part_work, work_pixels / reference_pixels,
                                     pixels / reference_pixels, req.split_factor, request, r.parts);
    r.basis.work_model_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    r.basis.work_estimate_ms = work->estimate_ms;
    r.basis.volume_basis = "work";
    r.basis.volume_basis_note = "the file's estimated work (" + std::to_string(work->frames) +
                                "-frame collection sequence at " + image_text(work_pixels) + ", estimated in " +
                                std::to_string(work->estimate_ms).substr(0, 5) + " ms) and the work model";
    if (!req.part_work.empty())
      r.basis.volume_basis_note += "; the slowest of " + std::to_string(req.part_work.size()) + " split parts";
    if (!volume.used_fit) {
      volume = volume_step_by_size(cache, collected, request, known);
      r.basis.volume_basis = "size";
      r.basis.volume_basis_note = "size model: no collected volume has counted work (collected before schema 9); "
                                  "recollect to plan from the scene's work";
      r.warnings.push_back("the database has no counted work: the volume step falls back to the size model");
    }
  } else {
    volume = volume_step_by_size(cache, collected, request, known);
    r.basis.volume_basis = "size";
    r.basis.volume_basis_note = "size model: --file-size gives no scene whose work could be estimated "
                                "(give --volume FILE for the work model)";
  }
  r.basis.volume_step = volume.summary;
  if (volume.used_fit) r.basis.errors.push_back(volume.source);
  r.warnings.insert(r.warnings.end(), volume.warnings.begin(), volume.warnings.end());

  TimesByKey times;
  for (std::size_t d = 0; d < collected.devices.size(); ++d) times[collected.devices[d].key] = volume.times[d];
  list_measured(collected, r.basis);

  const auto gpus = subset(collected, [](const model::Device& d, const model::Workload&) { return d.device_type == "gpu"; });
  const bool use_model = r.basis.measured_gpus >= std::size_t(min_model_gpus);
  if (req.model && !use_model)
    r.warnings.push_back("--model " + *req.model + " needs " + std::to_string(min_model_gpus) +
                         " or more measured GPUs; with " + std::to_string(r.basis.measured_gpus) +
                         " the answer scales by bandwidth instead");
  GpuStage stage;
  if (use_model) stage = model_stage(cache, gpus, times, request, known, req.model);
  if (!stage.predict && r.basis.measured_gpus == 0) {
    auto transfer = transfer_stage(db, cache, collected, times, request);
    if (transfer.predict) stage = std::move(transfer);
    else stage.warnings.insert(stage.warnings.end(), transfer.warnings.begin(), transfer.warnings.end());
  }
  if (!stage.predict) {
    auto fallback = scaling_stage(db, cache, collected, times);
    fallback.warnings.insert(fallback.warnings.begin(), stage.warnings.begin(), stage.warnings.end());
    fallback.candidates = stage.candidates;
    stage = std::move(fallback);
  }
  r.basis.method = stage.method;
  r.basis.model = stage.model;
  r.basis.validated = stage.validated;
  r.basis.candidates = stage.candidates;
  r.basis.errors.insert(r.basis.errors.end(), stage.sources.begin(), stage.sources.end());
  r.warnings.insert(r.warnings.end(), stage.warnings.begin(), stage.warnings.end());
  if (stage.validated) {
    r.basis.note = "cross-validated: " + stage.model + " leaving out one of " + std::to_string(r.basis.measured_gpus) +
                   " measured GPUs at a time";
  } else {
    r.basis.note = "error not validated: " + std::to_string(r.basis.measured_devices) + " measured device(s)";
    if (stage.method == "cpu-to-gpu-transfer")
      r.warnings.push_back("no GPU was measured: every GPU time is a measured CPU time transferred by " + stage.model +
                           ", learned from imported CPU and GPU timings of other kernels; its interval is that "
                           "transfer's held-out error, not one measured on ray casting: collect a GPU to know");
    else if (r.basis.measured_gpus == 0)
      r.warnings.push_back("no GPU was measured: every GPU time is a CPU timing scaled by bandwidth, an "
                           "order-of-magnitude estimate until GPUs are collected");
  }

  r.basis.collected_pixels = model::common_collect_pixels(db);
  // The work path estimated the work at the collected image where it could (the request's aspect).
  const double stage_pixels = volume.from_work ? work_pixels : r.basis.collected_pixels;
  if (pixels != stage_pixels)
    r.warnings.push_back("image " + std::to_string(req.width) + "x" + std::to_string(req.height) +
                         ": times scaled from the collected " + image_text(stage_pixels) +
                         " by pixel count (x" + format_factor(pixels / stage_pixels) +
                         "), a rule, not validated");

  const double factor = known < 0 ? size_extrapolation(request.bytes, min_bytes, max_bytes) : 1;
  const bool extrapolation_measured =
      factor > 1 && volume.used_fit && measured_extrapolation(cache, collected, volume, factor, r);
  if (factor > 1 && !extrapolation_measured)
    r.warnings.push_back("volume size " + format_size(request.bytes) + " lies outside the collected " +
                         format_size(min_bytes) + " to " + format_size(max_bytes) + ": the volume step extrapolates by x" +
                         format_factor(factor) + " and the intervals are widened by x" + format_factor(std::cbrt(factor)) +
                         " each side, a rule: " + r.basis.extrapolation_note + " (collect a volume of about this size, "
                         "or a size ladder: collect --ladder)");

  RowContext context{req, r.need, pixels / reference_pixels, collected, volume, stage, device_limits(db),
                     r.basis.collected_pixels, extrapolation_measured};
  std::vector<PlanRow> rows = catalog_rows(context, catalog);
  const auto measured = measured_rows(context);
  rows.insert(rows.end(), measured.begin(), measured.end());
  finish(r, std::move(rows));
  return r;
}

}  // namespace volperf::plan
