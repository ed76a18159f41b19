#include "plan/size_stage.hpp"

#include "plan/memory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <numeric>
#include <set>

#include "model/model.hpp"

namespace volperf::plan {
namespace {

struct Known {
  double bytes, voxels, ms;
};

// The cube-root rule from the volumes of one size (several volumes of that size are averaged).
double cube_root_rule(const std::vector<Known>& points, const model::Workload& request) {
  double ms = 0, voxels = 0, bytes = 0;
  for (const auto& p : points) ms += p.ms, voxels += p.voxels, bytes += p.bytes;
  const double n = double(points.size());
  ms /= n, voxels /= n, bytes /= n;
  const bool by_voxels = request.voxels > 0 && voxels > 0;
  const double ratio = by_voxels ? request.voxels / voxels : request.bytes / bytes;
  return ms * std::cbrt(ratio);
}

struct Monotone {
  double ms;
  std::string note;  // how the fit's own answer was changed, empty when it was kept
};

// The fit `g` made non-decreasing in size on one device (see volume_step_by_size in the header).
Monotone monotone_in_size(const std::function<double(double)>& g, const std::vector<Known>& points, double bytes) {
  std::map<double, std::pair<double, int>> by_size;  // bytes -> (sum of measured ms, count)
  for (const auto& p : points) by_size[p.bytes].first += p.ms, ++by_size[p.bytes].second;
  double floor_ms = 0, first_ms = 0, last_ms = 0;
  bool first = true;
  for (const auto& [size, sum] : by_size) {
    const double fitted = g(size), mean = sum.first / sum.second;
    const double c = std::isfinite(fitted) ? std::max(fitted, mean) : mean;
    if (first) first_ms = c, first = false;
    last_ms = std::max(last_ms, c);
    if (size <= bytes) floor_ms = last_ms;
  }
  const double smallest = by_size.begin()->first, largest = by_size.rbegin()->first;
  if (bytes < smallest)
    return {first_ms * std::cbrt(bytes / smallest), "cube-root rule below the smallest collected size"};
  const double fitted = std::isfinite(g(bytes)) ? g(bytes) : 0;
  double ms = std::max(fitted, floor_ms);
  std::string note = ms > fitted * (1 + 1e-9) ? "raised to the time of a smaller collected volume" : "";
  if (bytes > largest) {
    const double rule = last_ms * std::cbrt(bytes / largest);
    if (rule > ms) ms = rule, note = "cube-root rule beyond the largest collected size";
  }
  return {ms, note};
}

}  // namespace

double size_extrapolation(double bytes, double min_bytes, double max_bytes) {
  if (!(min_bytes > 0) || !(max_bytes >= min_bytes) || !std::isfinite(max_bytes) || !(bytes > 0)) return 1;
  return bytes > max_bytes ? bytes / max_bytes : bytes < min_bytes ? min_bytes / bytes : 1;
}

model::Interval widen_for_size_extrapolation(model::Interval interval, double factor) {
  if (!(factor > 1)) return interval;
  const double w = std::cbrt(factor);
  interval.low_ms /= w, interval.high_ms *= w;
  return interval;
}

std::string format_factor(double factor) {
  char buf[32];
  std::snprintf(buf, sizeof buf, factor < 1000 ? "%.4g" : factor < 1e6 ? "%.0f" : "%.3g", factor);
  return buf;
}

VolumeStep volume_step_by_size(CvCache& cache, const model::Dataset& data, const model::Workload& request, int known) {
  VolumeStep out;
  out.times.resize(data.devices.size());
  std::vector<std::vector<Known>> per_device(data.devices.size());
  for (const auto& o : data.rows) {
    const auto& w = data.workloads[std::size_t(o.workload)];
    if (o.workload == known) {
      auto& t = out.times[std::size_t(o.device)];
      t.ms = o.time_ms, t.measured = true, t.how = "measured (" + w.name + ")";
      t.min_bytes = t.max_bytes = w.bytes;
      continue;
    }
    if (w.bytes > 0) per_device[std::size_t(o.device)].push_back({w.bytes, w.voxels, o.time_ms});
  }

  std::unique_ptr<model::Model> fit;
  std::size_t rule_devices = 0;
  for (std::size_t d = 0; d < data.devices.size(); ++d) {
    auto& t = out.times[d];
    const auto& points = per_device[d];
    if (t.measured || points.empty()) continue;
    std::set<double> sizes;
    for (const auto& p : points) sizes.insert(p.bytes);
    t.min_bytes = *sizes.begin(), t.max_bytes = *sizes.rbegin();
    t.fitted = true;
    if (sizes.size() == 1) {
      t.ms = cube_root_rule(points, request);
      t.how = "cube-root rule from " + std::to_string(points.size()) + " collected volume(s) of " +
              format_size(points.front().bytes);
      ++rule_devices;
      continue;
    }
    if (!fit) {
      fit = model::make_model(size_model);
      std::vector<std::size_t> all(data.rows.size());
      std::iota(all.begin(), all.end(), 0);
      fit->fit(data, all, {model::Scheme::UnseenVolume});
    }
    auto g = [&](double bytes) {
      model::Workload at = request;
      at.bytes = bytes;
      return fit->predict_ms(data.devices[d], at);
    };
    const Monotone m = monotone_in_size(g, points, request.bytes);
    t.ms = m.ms;
    t.how = std::string(size_model) + " (" + fit->kept_features().front() + ") over " +
            std::to_string(points.size()) + " collected volumes, " + std::to_string(sizes.size()) + " sizes" +
            (m.note.empty() ? "" : "; " + m.note);
    out.used_fit = true;
  }

  if (out.used_fit) {
    const auto cv = cache.get(size_model, data, model::Scheme::UnseenVolume, "raycast-size");
    set_volume_error(out, cv, size_model, "size fit", "form " + fit->kept_features().front(),
                     "collected ray-caster timings, leave one volume out", data.devices.size());
    out.summary = std::string(size_model) + " size fit, form " + fit->kept_features().front();
  }
  if (rule_devices) {
    out.summary += std::string(out.summary.empty() ? "" : "; ") + "cube-root rule on " +
                   std::to_string(rule_devices) + " device(s) with one collected size";
    out.warnings.push_back("the cube-root size rule (time ~ voxels^(1/3), the samples along a ray) is not validated "
                           "on this data: collect volumes of two or more sizes");
  }
  if (out.summary.empty()) out.summary = "measured: the requested volume was collected";
  return out;
}

void set_volume_error(VolumeStep& out, const CrossValidated& cv, const std::string& model_name, const std::string& fit,
                      const std::string& form, const std::string& data, std::size_t devices) {
  out.source.kind = out.interval_kind;
  out.source.transfer = "volume-to-volume";
  out.source.coverage_80 = cv.coverage_80;
  out.source.model = model_name;
  out.source.data = data;
  out.source.devices = devices;
  out.source.timings = cv.rows;
  out.source.errors = cv.log_errors.size();
  out.source.median_rel_error = cv.median_rel_error;
  out.source.from_cache = cv.from_cache;
  out.source.cv_ms = cv.cv_ms;
  out.source.description = fit + " (" + model_name + ", " + form + ") held out one collected volume at a time: " +
                           std::to_string(cv.log_errors.size()) + " errors";
  if (cv.log_errors.size() >= 3)
    out.band = ErrorBand(cv.log_errors);
  else
    out.warnings.push_back("the " + fit + "'s error is not validated: only " + std::to_string(cv.log_errors.size()) +
                           " held-out volume prediction(s); collect more volumes");
}

}  // namespace volperf::plan
