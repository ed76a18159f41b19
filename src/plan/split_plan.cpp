#include "plan/split_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

#include "core/error.hpp"
#include "core/stats.hpp"
#include "plan/split_check.hpp"

namespace volperf::plan {
namespace {

// The shape the split cuts: the file's or --dims; with --file-size alone, the cube of the most voxels the
// size allows (as the memory check assumes).
std::array<std::uint32_t, 3> split_dims(const VolumeShape& shape, std::string& basis) {
  if (shape.dims) {
    basis = "the volume's dimensions";
    return *shape.dims;
  }
  const double side = std::floor(std::cbrt(shape.file_bytes * 8.0 / shape.bits.value_or(8)) + 1e-6);
  if (side < 2 || side > 4294967295.0) fail_usage("--gpus: a volume of " + format_size(shape.file_bytes) + " cannot be split");
  basis = "size only: a " + std::to_string(std::uint64_t(side)) + "^3 cube of " + std::to_string(shape.bits.value_or(8)) +
          "-bit voxels (give --dims and --bits for the real shape)";
  const auto s = std::uint32_t(side);
  return {s, s, s};
}

// The sub-request of one N: the largest part's shape; the part work when the file's is estimated.
PlanRequest part_request(const PlanRequest& req, const SplitOption& o, const scene::SplitWorkEstimate* work) {
  PlanRequest r = req;
  r.max_price.reset();  // the price filter applies to N x the price
  r.top.reset();
  if (o.gpus == 1) return r;  // the one-GPU plan exactly as without --gpus
  const auto d = o.split.parts[o.largest].voxel_dims();
  r.shape.dims = d;
  r.shape.file_bytes = o.part_file_bytes;
  r.content_hash.reset();  // a part was never collected
  r.work.reset();
  if (work)
    for (std::size_t p = 0; p < work->parts.size(); ++p)
      r.part_work.push_back({work->parts[p], double(o.split.parts[p].voxels()) * req.shape.bits.value_or(8) / 8,
                             double(o.split.parts[p].voxels())});
  return r;
}

double largest_usable(const std::vector<CatalogGpu>& catalog) {
  double best = 0;
  for (const auto& g : catalog) best = std::max(best, usable_vram_share * g.vram_gb * 1e9);
  return best;
}

}  // namespace

const PlanResult* SplitPlanResult::first_plan() const {
  // The requested N's plan; with auto the first split one answered (its volume step is a split's), else N = 1.
  for (const auto& o : options)
    if (o.plan && (gpus ? o.gpus == *gpus : o.gpus > 1)) return &*o.plan;
  for (const auto& o : options)
    if (o.plan) return &*o.plan;
  return nullptr;
}

// Split frames measured in this database (collect --split) are the only check of the split prediction itself
// (the one-GPU band is the error of whole frames), fitted on the other volumes (plan/split_check.hpp).
std::vector<SplitCheck> measured_split_checks(const store::Database& db) {
  const auto splits = store::split_results(db);
  if (splits.empty()) return {};  // the dataset and the fits only where there is something to check
  const auto data = model::load_dataset(db, {.source = "collected", .device_type = std::nullopt,
                                             .image_pixels = model::common_collect_pixels(db)});
  std::string note;
  return split_checks(splits, data, note);
}

// Where a device has enough checks, its parts are calibrated (split_calibration) and every N > 1 interval
// is widened to hold at least the conformal band of the calibrated errors (leave one volume out). Without
// enough, the raw errors' band, or, without any, the answer says the split prediction is unchecked.
void widen_by_split_checks(const std::vector<SplitCheck>& checks, const std::map<std::string, double>& factors,
                           std::map<std::string, std::vector<SplitRow>>& by_gpu, const PlanRequest& req,
                           std::vector<std::string>& warnings) {
  const double coverage = req.coverage;
  const std::vector<double> errors = factors.empty() ? split_log_errors(checks) : calibrated_split_log_errors(checks);
  for (const auto& [device, factor] : factors) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "split calibration: parts measured on %s took %.2fx the work model's prediction (median over its "
                  "measured split frames); its parts are predicted with that factor",
                  device.c_str(), factor);
    warnings.push_back(text);
  }
  if (errors.size() < 3) {
    warnings.push_back("the split prediction (slowest part, imbalance) is not checked against split frames measured in "
                       "this database" + std::string(errors.empty() ? "" : " (fewer than 3 volume x N groups)") +
                       "; 'volperf collect --split N' measures them, and the intervals then include their errors");
    return;
  }
  const auto [lo, hi] = stats::conformal_band(errors, coverage);
  char text[320];
  std::snprintf(text, sizeof text,
                "split frames measured in this database (%zu volume x N groups, leave one volume out): the slowest part "
                "was %+.0f %% to %+.0f %% off the %sprediction (%.0f %% band); the N > 1 intervals hold that band",
                errors.size(), 100 * std::expm1(lo), 100 * std::expm1(hi), factors.empty() ? "" : "calibrated ",
                100 * coverage);
  warnings.push_back(text);
  for (auto& [key, rows] : by_gpu)
    for (auto& s : rows) {
      // A row without an interval (its time is not validated) gets none from these errors alone.
      if (s.gpus <= 1 || !(s.row.predicted_ms > 0) || !std::isfinite(s.row.low_ms)) continue;
      PlanRow& r = s.row;
      r.low_ms = std::min(r.low_ms, r.predicted_ms * std::exp(std::min(0.0, lo)));
      r.high_ms = std::max(r.high_ms, r.predicted_ms * std::exp(std::max(0.0, hi)));
      r.wide_interval = r.high_ms > wide_interval_ratio * r.low_ms;
      // As split_rows decides it, on the widened interval.
      r.meets_target = req.budget_ms && (r.wide_interval ? r.high_ms : r.predicted_ms) <= *req.budget_ms && r.memory.fits;
    }
}

SplitPlanResult plan_split(const store::Database& db, bool writable, const std::vector<CatalogGpu>& catalog,
                           const PlanRequest& request, const SplitRequest& split) {
  const std::vector<SplitCheck> checks = measured_split_checks(db);
  PlanRequest req = request;
  req.split_factor = split_calibration(checks);
  SplitPlanResult out;
  out.request = req;
  out.gpus = split.gpus;
  out.resident = split.resident;
  out.dims = split_dims(req.shape, out.shape_basis);
  std::vector<int> counts;
  if (split.gpus) {
    if (*split.gpus != 1) counts.push_back(1);  // the one-GPU band is the interval's floor
    counts.push_back(*split.gpus);
  } else {
    for (int n = 1; n <= max_split_gpus; n *= 2) counts.push_back(n);
  }
  const double bytes_per_voxel = req.shape.bits.value_or(8) / 8.0;
  const double usable = largest_usable(catalog);
  for (int n : counts) {
    SplitOption o;
    o.gpus = n;
    try {
      o.split = scene::kd_split(out.dims, n);
    } catch (const std::invalid_argument& e) {
      if (split.gpus && n == *split.gpus) fail_usage(std::string("--gpus ") + std::to_string(n) + ": " + e.what());
      o.refused = e.what();
      out.options.push_back(std::move(o));
      continue;
    }
    for (std::size_t p = 1; p < o.split.parts.size(); ++p)
      if (o.split.parts[p].voxels() > o.split.parts[o.largest].voxels()) o.largest = p;
    const auto& largest = o.split.parts[o.largest];
    o.part_file_bytes = n == 1 ? req.shape.file_bytes : double(largest.voxels()) * bytes_per_voxel;
    VolumeShape shape = req.shape;
    if (n > 1) shape = {o.part_file_bytes, largest.voxel_dims(), req.shape.bits};
    o.need = memory_need(shape, req.width, req.height);
    if (n > 1) o.need.image += composite_bytes_per_pixel * double(req.width) * req.height;
    // N = 1 is always planned: its band is the split rows' floor. Auto skips an N no catalog GPU holds.
    const bool needed = split.gpus || n == 1 || o.need.total() <= usable;
    if (!needed) {
      o.refused = "no catalog GPU holds a part (" + format_size(o.need.total()) + " per GPU)";
      out.options.push_back(std::move(o));
      continue;
    }
    std::optional<scene::SplitWorkEstimate> work;
    if (split.part_work && n > 1) {
      work = split.part_work(o.split);
      o.estimate_ms = work->estimate_ms;
      for (const auto& w : work->parts) o.part_work.push_back(w.work);
    }
    try {
      o.plan = plan(db, writable, catalog, part_request(req, o, work ? &*work : nullptr));
    } catch (const Error& e) {
      // A size no collected trend reaches: this N is not answered, a larger one may be.
      if (e.kind() != ErrorKind::Usage || (split.gpus && n == *split.gpus)) throw;
      o.refused = e.what();
    }
    out.options.push_back(std::move(o));
  }

  const PlanResult* single = out.options.front().gpus == 1 && out.options.front().plan ? &*out.options.front().plan : nullptr;
  std::map<std::string, std::vector<SplitRow>> by_gpu;  // every answered N of each GPU, in N order
  std::vector<std::string> order;
  for (const auto& o : out.options) {
    if (split.gpus && o.gpus != *split.gpus) continue;
    for (auto& s : split_rows(o, single, catalog, req, split.resident)) {
      const std::string key = s.row.source + "/" + s.row.name;
      if (!by_gpu.count(key)) order.push_back(key);
      by_gpu[key].push_back(std::move(s));
    }
  }
  widen_by_split_checks(checks, req.split_factor, by_gpu, req, out.warnings);
  std::set<std::string> seen;
  for (const auto& o : out.options)
    if (o.plan)
      for (const auto& w : o.plan->warnings) {
        const std::string text = o.gpus > 1 ? "N = " + std::to_string(o.gpus) + ": " + w : w;
        if (seen.insert(w).second) out.warnings.push_back(text);  // the same words at another N once
      }
  finish_split(out, by_gpu, order, catalog);
  return out;
}

}  // namespace volperf::plan
