#include "plan/cv_cache.hpp"

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "build_info.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/util.hpp"
#include "model/extrapolation.hpp"
#include "model/linear_model.hpp"
#include "model/validate.hpp"
#include "store/plan_cache.hpp"

namespace volperf::plan {
namespace {

// Bump when what is stored, or how it is computed outside the model code, changes.
constexpr int cache_format = 2;

void put(std::string& s, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g;", v);
  s += buf;
}

void put(std::string& s, const std::string& v) { s += v + '\x1f'; }

// A stored figure: NULL for one that could not be computed.
std::optional<double> finite_or_none(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

void put_frame(std::string& s, const model::FrameWork& f) {
  for (double v : {f.rays, f.samples, f.bricks_visited, f.working_set_bytes, f.voxels_per_pixel, f.pixels, f.ms}) put(s, v);
}

}  // namespace

std::string fingerprint(const model::Dataset& data, const std::string& model_name, const model::FitContext& context) {
  std::string s;
  put(s, std::to_string(cache_format));
  put(s, std::string(build::version) + " " + build::git_revision);
  put(s, model_name);
  put(s, model::to_string(context.selection));
  if (context.selection == model::Scheme::Transfer) put(s, context.from_type + ">" + context.to_type);
  for (const auto& d : data.devices) {
    for (const auto* t : {&d.key, &d.name, &d.vendor, &d.architecture, &d.device_type}) put(s, *t);
    for (double v : {d.vendor_bandwidth_gbs, d.measured_bandwidth_gbs, d.stream_processors, d.clock_mhz, d.fp32_gflops})
      put(s, v);
  }
  for (const auto& w : data.workloads) {
    for (const auto* t : {&w.name, &w.family, &w.source}) put(s, *t);
    for (double v : {w.bytes, w.voxels, w.fill, w.rays, w.samples, w.working_set, w.frames_scale}) put(s, v);
    for (const auto& f : w.frames) put_frame(s, f);
  }
  for (const auto& o : data.rows) {
    put(s, double(o.device));
    put(s, double(o.workload));
    put(s, o.time_ms);
    for (const auto& f : o.frames) put_frame(s, f);
  }
  return util::hex64(util::fnv1a64(s));
}

CrossValidated CvCache::get(const std::string& model_name, const model::Dataset& data, model::Scheme scheme,
                            const std::string& data_kind) {
  return get(model_name, data, model::FitContext{scheme}, data_kind);
}

CrossValidated CvCache::get(const std::string& model_name, const model::Dataset& data,
                            const model::FitContext& context, const std::string& data_kind) {
  const model::Scheme scheme = context.selection;
  const std::string key = fingerprint(data, model_name, context);
  CrossValidated out;
  out.model = model_name;
  out.scheme = scheme;
  if (has_table_) {
    try {
      if (const auto cached = store::find_plan_cache(db_, key)) {
        out.rows = std::size_t(cached->rows);
        out.predicted = std::size_t(cached->predicted);
        out.median_rel_error = cached->median_rel_error.value_or(model::missing);
        out.mean_rel_error = cached->mean_rel_error.value_or(model::missing);
        out.log_errors = cached->log_errors;
        out.cv_ms = cached->cv_ms;
        out.coverage_80 = cached->coverage_80.value_or(model::missing);
        out.from_cache = true;
        return out;
      }
    } catch (const Error& e) {  // an older database opened read-only has no plan_cache yet
      has_table_ = false;
      log::verbose(std::string("plan cache unavailable: ") + e.what());
    }
  }

  const auto start = std::chrono::steady_clock::now();
  const model::Validation v = model::cross_validate(model_name, data, context);
  out.cv_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  out.rows = v.summary.rows;
  out.predicted = v.summary.predicted;
  out.median_rel_error = v.summary.median_rel_error;
  out.mean_rel_error = v.summary.mean_rel_error;
  out.coverage_80 = v.summary.coverage_80;
  for (const auto& p : v.predictions)
    if (p.predicted_ms > 0) out.log_errors.push_back(std::log(p.measured_ms / p.predicted_ms));
  std::sort(out.log_errors.begin(), out.log_errors.end());

  if (writable_ && has_table_) {
    try {
      store::PlanCacheEntry entry;
      entry.rows = std::int64_t(out.rows), entry.predicted = std::int64_t(out.predicted);
      entry.median_rel_error = finite_or_none(out.median_rel_error), entry.mean_rel_error = finite_or_none(out.mean_rel_error);
      entry.coverage_80 = finite_or_none(out.coverage_80), entry.log_errors = out.log_errors, entry.cv_ms = out.cv_ms;
      store::replace_plan_cache(db_, key, model_name, model::to_string(scheme), data_kind, entry);
    } catch (const Error& e) {  // busy or read-only: the answer stands, it is just not kept
      log::verbose(std::string("plan cache not written: ") + e.what());
    }
  }
  return out;
}

Extrapolated CvCache::extrapolation(const std::string& model_name, const model::Dataset& data,
                                   const std::string& data_kind) {
  std::string caps;
  for (double c : model::default_extrapolation_caps()) put(caps, c);
  const std::string key =
      util::hex64(util::fnv1a64("extrapolation|" + caps + "|" + fingerprint(data, model_name, {model::Scheme::UnseenVolume})));
  Extrapolated out;
  out.model = model_name;
  if (has_table_) {
    try {
      if (const auto cached = store::find_plan_cache(db_, key); cached && cached->ratios.size() == cached->log_errors.size()) {
        out.ratios = cached->ratios;
        out.log_errors = cached->log_errors;
        out.median_rel_error = cached->median_rel_error.value_or(model::missing);
        out.coverage_80 = cached->coverage_80.value_or(model::missing);
        out.cv_ms = cached->cv_ms;
        out.from_cache = true;
        return out;
      }
    } catch (const Error& e) {
      has_table_ = false;
      log::verbose(std::string("plan cache unavailable: ") + e.what());
    }
  }
  const model::ExtrapolationValidation v = model::leave_larger_out(model_name, data);
  out.cv_ms = v.fit_ms;
  out.fits = v.fits;
  std::vector<const model::ExtrapolationError*> sorted;
  for (const auto& e : v.errors) sorted.push_back(&e);
  std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->ratio < b->ratio; });
  for (const auto* e : sorted) {
    out.ratios.push_back(e->ratio);
    out.log_errors.push_back(e->log_error());
  }
  const model::ExtrapolationSummary all = model::summarize(v.errors);
  out.median_rel_error = all.median_rel_error;
  out.coverage_80 = all.coverage_80;
  if (writable_ && has_table_) {
    try {
      store::PlanCacheEntry entry{std::int64_t(out.log_errors.size()), std::int64_t(out.log_errors.size()),
                                  finite_or_none(out.median_rel_error), std::nullopt, finite_or_none(out.coverage_80),
                                  out.log_errors, out.ratios, out.cv_ms};
      store::replace_plan_cache(db_, key, model_name, "extrapolation", data_kind, entry);
    } catch (const Error& e) {
      log::verbose(std::string("plan cache not written: ") + e.what());
    }
  }
  return out;
}

}  // namespace volperf::plan
