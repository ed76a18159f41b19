#include "plan/rows.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/util.hpp"

namespace volperf::plan {
namespace {

std::string fps_text(double fps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, fps >= 100 ? "%.0f fps" : "%.3g fps", fps);
  return buf;
}

// Reasons that concern the volume rather than the GPU: a size beyond the collected ones, and how far.
std::vector<std::string> workload_extrapolation(const RowContext& c, double min_bytes, double max_bytes) {
  const double b = c.request.shape.file_bytes;
  const double factor = size_extrapolation(b, min_bytes, max_bytes);
  if (!(factor > 1)) return {};
  const std::string interval = c.extrapolation_measured ? "interval: the measured error of extrapolating that far"
                                                        : "interval widened x" + format_factor(std::cbrt(factor)) + " each side";
  return {"volume size " + format_size(b) + " outside the collected " + format_size(min_bytes) + " to " +
          format_size(max_bytes) + " (x" + format_factor(factor) + "; " + interval + ")"};
}

// A catalog GPU's row before any time: what it is, its price and whether the volume fits it.
PlanRow catalog_row(const CatalogGpu& gpu, const MemoryNeed& need) {
  PlanRow row;
  row.name = gpu.name, row.vendor = gpu.vendor, row.architecture = gpu.architecture, row.source = "catalog";
  row.vram_gb = gpu.vram_gb;
  row.price_usd = gpu.price_usd;
  row.memory = check_memory(need, gpu.vram_gb * 1e9, std::nullopt);
  return row;
}

// A measured device's row before any time; its memory and price where the database has its limits.
PlanRow measured_row(const model::Device& dev, const DeviceLimits* limits, const MemoryNeed& need) {
  PlanRow row;
  row.name = dev.name, row.vendor = dev.vendor, row.architecture = dev.architecture;
  row.device_type = dev.device_type, row.source = "measured";
  if (limits) {
    row.vram_gb = limits->global_mem_bytes / 1e9;
    row.price_usd = limits->price_usd;
    row.memory = check_memory(need, limits->global_mem_bytes, limits->max_alloc_bytes);
  }
  return row;
}

const DeviceLimits* limits_of(const std::map<std::string, DeviceLimits>& limits, const std::string& key) {
  const auto it = limits.find(key);
  return it == limits.end() ? nullptr : &it->second;
}

// `size_factor`: how far the volume step extrapolated for this row (1: within the collected sizes).
void set_time(PlanRow& row, const RowContext& c, double ms_reference, const ErrorBand& band, const std::string& basis,
              double size_factor = 1) {
  row.predicted_ms = ms_reference * c.pixel_scale;
  const auto& budget = c.request.budget_ms;
  if (!band.empty() && row.predicted_ms > 0) {
    const auto i = widen_for_size_extrapolation(band.interval(row.predicted_ms, c.request.coverage), size_factor);
    row.low_ms = i.low_ms, row.high_ms = i.high_ms;
    row.interval_basis = basis;
    // Conservative where the size is extrapolated: as if the time were at the widened side's ratio.
    if (budget) row.confidence = band.probability_within(row.predicted_ms * std::cbrt(std::max(size_factor, 1.0)), *budget);
  } else {
    row.interval_basis = "none";
  }
  row.wide_interval = row.high_ms > wide_interval_ratio * row.low_ms;
  // A wide interval cannot say a GPU meets the target unless all of it does.
  row.meets_target = budget && (row.wide_interval ? row.high_ms : row.predicted_ms) <= *budget && row.memory.fits;
  if (row.price_usd && row.predicted_ms > 0) row.fps_per_dollar = 1000.0 / row.predicted_ms / *row.price_usd;
}

// P(meeting the target) as the answer ranks rows: the confidence, else 1 or 0 by the predicted time; -1
// without a target or a time.
double chance(const PlanRow& row, const PlanRequest& q) {
  if (!q.budget_ms || !(row.predicted_ms > 0)) return -1;
  if (std::isfinite(row.confidence)) return row.confidence;
  return row.predicted_ms <= *q.budget_ms ? 1 : 0;
}

}  // namespace

std::string percent_text(double p) {
  return std::isfinite(p) ? std::to_string(int(std::round(100 * p))) + " %" : "unknown";
}

std::string ms_text(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ms >= 100 ? "%.0f ms" : ms >= 1 ? "%.1f ms" : "%.3f ms", ms);
  return buf;
}

std::string image_text(double pixels) {
  const double side = std::sqrt(pixels);
  char buf[48];
  if (side == std::floor(side)) std::snprintf(buf, sizeof buf, "%.0fx%.0f", side, side);
  else std::snprintf(buf, sizeof buf, "%.0f pixels", pixels);
  return buf;
}

bool likely_meets(const PlanRow& row, const PlanRequest& q) { return row.memory.fits && chance(row, q) >= 0.5; }

bool surely_meets(const PlanRow& row, const PlanRequest& q) {
  if (!q.budget_ms || !row.memory.fits || !(row.predicted_ms > 0)) return false;
  if (row.high_ms > 0) return row.high_ms <= *q.budget_ms;
  return row.interval_basis == "measured" && row.predicted_ms <= *q.budget_ms;
}

std::vector<PlanRow> catalog_rows(const RowContext& c, const std::vector<CatalogGpu>& catalog) {
  double min_bytes = INFINITY, max_bytes = 0;
  for (const auto& w : c.collected.workloads) min_bytes = std::min(min_bytes, w.bytes), max_bytes = std::max(max_bytes, w.bytes);
  ErrorBand band = c.stage.band;
  if (c.stage.uses_volume_fit && !band.empty()) band = ErrorBand::combine(c.volume.band, band);
  const auto gpu_errors = std::make_shared<const ErrorBand>(c.stage.band);
  const auto volume_errors =
      std::make_shared<const ErrorBand>(c.stage.uses_volume_fit && !c.stage.band.empty() ? c.volume.band : ErrorBand());
  const std::string basis = c.stage.validated ? "cv" : c.stage.method == "cpu-to-gpu-transfer" ? "transfer-cv" : "proxy";
  std::string model = c.stage.model;
  if (c.stage.uses_volume_fit && c.volume.used_fit) model += " + " + c.volume.model;

  std::vector<PlanRow> rows;
  for (const auto& gpu : catalog) {
    PlanRow row = catalog_row(gpu, c.need);
    const GpuPrediction p = c.stage.predict(gpu);
    row.model = model;
    row.detail = p.detail;
    row.extrapolation = p.extrapolation;
    // Beyond the collected sizes the interval is widened on the work step too: its error was measured on
    // volumes of the collected sizes only.
    for (auto& reason : workload_extrapolation(c, min_bytes, max_bytes)) row.extrapolation.push_back(reason);
    const double size_factor = c.extrapolation_measured ? 1 : size_extrapolation(c.request.shape.file_bytes, min_bytes, max_bytes);
    set_time(row, c, p.ms, band, basis, size_factor * std::max(1.0, p.extrapolation_factor));
    row.gpu_errors = gpu_errors;
    row.volume_errors = volume_errors;
    row.error_shift = std::cbrt(std::max(size_factor * std::max(1.0, p.extrapolation_factor), 1.0));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<PlanRow> measured_rows(const RowContext& c) {
  std::vector<PlanRow> rows;
  for (std::size_t d = 0; d < c.collected.devices.size(); ++d) {
    const auto& dev = c.collected.devices[d];
    const DeviceTime& t = c.volume.times[d];
    if (!(t.ms > 0)) continue;
    PlanRow row = measured_row(dev, limits_of(c.limits, dev.key), c.need);
    row.model = t.measured ? "measured" : t.how.rfind("cube-root", 0) == 0 ? "cube-root rule" : c.volume.model;
    row.detail = t.how;
    if (t.fitted) row.extrapolation = workload_extrapolation(c, t.min_bytes, t.max_bytes);
    set_time(row, c, t.ms, t.fitted ? c.volume.band : ErrorBand(), t.fitted ? c.volume.interval_kind : "measured",
             t.fitted && !c.extrapolation_measured ? size_extrapolation(c.request.shape.file_bytes, t.min_bytes, t.max_bytes) : 1);
    const double pixels = double(c.request.width) * c.request.height;
    if (t.measured && pixels == c.collected_pixels) row.interval_basis = "measured";
    if (t.measured && pixels != c.collected_pixels) {
      // Measured only at the collected image size: elsewhere it is a pixel-count rule, and says so.
      const std::string scale = "x" + format_factor(pixels / c.collected_pixels);
      row.model = "measured, scaled by pixels";
      row.detail = "measured at " + image_text(c.collected_pixels) + " (" + t.how + "), scaled by pixels " + scale;
      row.extrapolation.push_back("image " + std::to_string(c.request.width) + "x" + std::to_string(c.request.height) +
                                  ": the measured " + image_text(c.collected_pixels) + " time scaled by pixel count (" +
                                  scale + "), a rule, not validated");
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {

// --vendor and --max-price, counted in the result; rows without a prediction are dropped (and counted) unless
// `keep_unpredicted`.
std::vector<PlanRow> filter_rows(PlanResult& r, std::vector<PlanRow> rows, bool keep_unpredicted) {
  const PlanRequest& q = r.request;
  r.considered = rows.size();
  std::vector<PlanRow> kept;
  for (auto& row : rows) {
    if (q.vendor && util::to_lower(row.vendor) != util::to_lower(*q.vendor)) {
      ++r.filtered_out;
      continue;
    }
    if (q.max_price && (!row.price_usd || *row.price_usd > *q.max_price)) {
      ++r.filtered_out;
      r.without_price += !row.price_usd;
      continue;
    }
    if (!keep_unpredicted && !(row.predicted_ms > 0)) {
      ++r.without_prediction;
      continue;
    }
    kept.push_back(std::move(row));
  }
  return kept;
}

// Why the times are uncertain, in words: what they rest on and its held-out error.
std::string basis_text(const PlanBasis& b) {
  std::string text = b.method == "cpu-to-gpu-transfer" ? "every GPU time is a CPU time transferred by " + b.model
                     : b.method == "bandwidth-scaling" ? "every GPU time is scaled by bandwidth"
                                                       : "times from " + b.model;
  for (const auto& e : b.errors)
    if (std::isfinite(e.median_rel_error)) {
      text += ", held-out median error " + percent_text(e.median_rel_error);
      break;
    }
  if (!b.extrapolation_note.empty()) text += "; " + b.extrapolation_note;
  return text;
}

std::string no_match_message(const PlanResult& r) {
  return "No catalog GPU or measured device matches the filters (" + std::to_string(r.filtered_out) + " of " +
         std::to_string(r.considered) + " filtered out" +
         (r.without_price ? ", " + std::to_string(r.without_price) + " of them without a launch price" : "") + ")";
}

}  // namespace

std::vector<PlanRow> memory_rows(const MemoryNeed& need, const std::vector<CatalogGpu>& catalog,
                                 const model::Dataset& collected, const std::map<std::string, DeviceLimits>& limits) {
  std::vector<PlanRow> rows;
  const auto memory_only = [](PlanRow& row) {
    row.model = "none";
    row.interval_basis = "none";
    row.detail = "memory only: no time model reaches this volume";
  };
  for (const auto& gpu : catalog) {
    rows.push_back(catalog_row(gpu, need));
    memory_only(rows.back());
  }
  for (const auto& dev : collected.devices) {
    const DeviceLimits* l = limits_of(limits, dev.key);
    if (!l) continue;  // no memory to state
    rows.push_back(measured_row(dev, l, need));
    memory_only(rows.back());
  }
  return rows;
}

void finish_memory_only(PlanResult& r, std::vector<PlanRow> rows, const std::string& why) {
  const PlanRequest& q = r.request;
  std::vector<PlanRow> kept = filter_rows(r, std::move(rows), true);
  r.memory_only = true;
  // Those that hold the volume first, the smallest of them first (what a buyer would take), then the rest
  // from the largest down (the nearest to holding it).
  std::stable_sort(kept.begin(), kept.end(), [](const PlanRow& a, const PlanRow& b) {
    if (a.memory.fits != b.memory.fits) return a.memory.fits;
    return a.memory.fits ? a.vram_gb < b.vram_gb : a.vram_gb > b.vram_gb;
  });
  std::size_t fitting = 0;
  for (const auto& row : kept) fitting += row.memory.fits;
  r.ranked = kept.size();
  const std::optional<PlanRow> smallest = fitting ? std::optional<PlanRow>(kept.front()) : std::nullopt;
  if (q.top && kept.size() > std::size_t(*q.top)) kept.resize(std::size_t(*q.top));
  r.rows = std::move(kept);
  if (r.rows.empty()) {
    r.message = no_match_message(r);
    return;
  }
  r.message = "No time for " + q.label + ": " + why + ". Memory: " + std::to_string(fitting) + " of " +
              std::to_string(r.ranked) + " hold it on one device (" + format_size(r.need.total()) + " needed)";
  if (smallest) {
    char vram[32];
    std::snprintf(vram, sizeof vram, "%.0f GB", smallest->vram_gb);
    r.message += ", the smallest " + smallest->name + " (" + vram + ")";
  }
  r.message += "; `--gpus auto` says how many of each hold it as parts";
}

void finish(PlanResult& r, std::vector<PlanRow> rows) {
  const PlanRequest& q = r.request;
  std::vector<PlanRow> kept = filter_rows(r, std::move(rows), false);
  std::stable_sort(kept.begin(), kept.end(), [](const PlanRow& a, const PlanRow& b) {
    return a.predicted_ms < b.predicted_ms;
  });
  if (r.without_prediction)
    r.warnings.push_back(std::to_string(r.without_prediction) + " device(s) left out: the model has no prediction for them");

  // Who meets the target, and the cheapest that does, among all rows the filters keep (before --top).
  std::size_t meeting = 0;
  for (const auto& row : kept) {
    if (likely_meets(row, q)) ++r.likely_meeting;
    if (surely_meets(row, q)) ++r.surely_meeting;
    if (likely_meets(row, q) && row.price_usd &&
        (!r.cheapest_likely || *row.price_usd < *r.cheapest_likely->price_usd))
      r.cheapest_likely = row;
    if (!row.meets_target) continue;
    ++meeting;
    if (row.price_usd && (!r.cheapest_meeting || *row.price_usd < *r.cheapest_meeting->price_usd)) r.cheapest_meeting = row;
  }
  r.meets_any = meeting > 0;
  r.ranked = kept.size();
  for (const auto& row : kept) {
    if (!(row.high_ms > 0 && row.low_ms > 0)) continue;
    r.ranking_only = r.ranking_only || row.wide_interval;
    if (!(row.high_ms / row.low_ms <= r.widest_span)) r.widest_span = row.high_ms / row.low_ms;
  }
  const int coverage = int(std::round(100 * q.coverage));
  if (r.ranking_only) {
    char span[32];
    std::snprintf(span, sizeof span, "%.0fx", r.widest_span);
    r.warnings.push_back(std::string("the ") + std::to_string(coverage) +
                         " % interval spans up to " + span + ": the ranking holds, the times do not; a GPU meets "
                         "the target only when its whole interval does");
  }
  // The most likely to meet the target (the highest confidence, then the fastest), before --top.
  const PlanRow* best = nullptr;
  for (const auto& row : kept)
    if (row.memory.fits && (!best || chance(row, q) > chance(*best, q))) best = &row;
  std::optional<PlanRow> best_chance;
  if (best) best_chance = *best;
  if (q.top && kept.size() > std::size_t(*q.top)) kept.resize(std::size_t(*q.top));
  r.rows = std::move(kept);
  char target[64] = "";
  if (q.budget_ms && q.fps) std::snprintf(target, sizeof target, "%g fps (%.1f ms)", *q.fps, *q.budget_ms);
  else if (q.budget_ms) std::snprintf(target, sizeof target, "%g ms per frame", *q.budget_ms);
  const std::string image = std::to_string(q.width) + "x" + std::to_string(q.height);
  if (r.rows.empty()) {
    r.message = no_match_message(r);
    return;
  }
  const PlanRow& fastest = r.rows.front();
  const std::string fastest_text = fastest.name + " at " + ms_text(fastest.predicted_ms) + " (" +
                                   fps_text(1000.0 / fastest.predicted_ms) + ")";
  if (!q.budget_ms) {
    r.message = "Ranked " + std::to_string(r.ranked) + " devices for " + q.label + " at " + image +
                " (no target given); fastest: " + fastest_text;
    return;
  }
  // The answer counts what the rows say: a GPU likely meets the target when its confidence is at least
  // 50 % (its predicted time within the budget where no error distribution exists), surely when its whole
  // interval is within it; both only where the volume fits. "No GPU meets" is never said of rows whose
  // best predicts many times the rate: it says how likely the best one is instead.
  std::size_t short_of_memory = 0;
  for (const auto& row : r.rows) short_of_memory += !row.memory.fits;
  const std::string of = " of " + std::to_string(r.ranked);
  if (r.likely_meeting == 0) {
    r.message = "None" + of + " is likely to meet " + std::string(target) + " for " + q.label + " at " + image;
    if (best_chance) {
      r.message += ": the best chance is " + best_chance->name + " (" + ms_text(best_chance->predicted_ms);
      if (std::isfinite(best_chance->confidence)) r.message += ", confidence " + percent_text(best_chance->confidence);
      r.message += ")";
    }
    r.message += "; fastest predicted: " + fastest_text;
    if (short_of_memory)
      r.message += "; " + std::to_string(short_of_memory) + " of the " + std::to_string(r.rows.size()) + " shown" +
                   " lack the memory (" + format_size(r.need.total()) + " needed)";
  } else {
    r.message = std::to_string(r.likely_meeting) + of + " likely meet " + target + " for " + q.label + " at " + image +
                " (confidence >= 50 %), " + std::to_string(r.surely_meeting) + " surely (the whole " +
                std::to_string(coverage) + " % interval); fastest: " + fastest_text;
    if (r.cheapest_likely) {
      const PlanRow& c = *r.cheapest_likely;
      char price[32];
      std::snprintf(price, sizeof price, "$%.0f", *c.price_usd);
      r.message += "; cheapest likely: " + c.name + " (" + price + ", " + ms_text(c.predicted_ms);
      if (std::isfinite(c.confidence)) r.message += ", confidence " + percent_text(c.confidence);
      r.message += ")";
    }
  }
  if (r.ranking_only) r.message += "; times uncertain beyond 10x (" + basis_text(r.basis) + ")";
}

}  // namespace volperf::plan
