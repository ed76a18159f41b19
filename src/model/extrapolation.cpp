#include "model/extrapolation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "core/parallel.hpp"
#include "core/stats.hpp"
#include "model/predictor.hpp"
#include "model/model.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace {

struct Fit {
  int held_out = 0;  // workload
  double cap = 1;
  std::vector<std::size_t> train, test;
  double largest = 0;  // bytes of the largest training workload
};

ExtrapolationValidation evaluate(const ModelFactory& make, const Dataset& data, std::vector<Fit> fits,
                                 std::chrono::steady_clock::time_point start);

}  // namespace

std::vector<double> default_extrapolation_caps() { return {1, 8, 64, 512, 4096}; }

ExtrapolationValidation leave_larger_out(const ModelFactory& make, const Dataset& data, const std::vector<double>& caps) {
  const auto start = std::chrono::steady_clock::now();
  // One fit per (held-out workload, distinct training set).
  std::vector<Fit> fits;
  for (std::size_t w = 0; w < data.workloads.size(); ++w) {
    const double bytes = data.workloads[w].bytes;
    if (!(bytes > 0)) continue;
    std::vector<std::size_t> previous_train;
    for (double cap : caps) {
      Fit f;
      f.held_out = int(w);
      f.cap = cap;
      std::vector<int> kept;
      for (std::size_t r = 0; r < data.rows.size(); ++r) {
        const int rw = data.rows[r].workload;
        if (rw == int(w)) {
          f.test.push_back(r);
          continue;
        }
        const double b = data.workloads[std::size_t(rw)].bytes;
        // Strictly smaller: a workload of the same size says nothing of extrapolation.
        if (b > 0 && b < bytes && b <= bytes / cap) {
          f.train.push_back(r);
          kept.push_back(rw);
          f.largest = std::max(f.largest, b);
        }
      }
      std::sort(kept.begin(), kept.end());
      kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
      if (kept.size() < 2 || f.test.empty() || f.train == previous_train) continue;
      previous_train = f.train;
      fits.push_back(std::move(f));
    }
  }

  return evaluate(make, data, std::move(fits), start);
}

ExtrapolationValidation fit_below(const std::string& model, const Dataset& data, double max_bytes) {
  const auto start = std::chrono::steady_clock::now();
  Fit f;
  f.held_out = -1;
  f.cap = 0;
  std::vector<int> kept;
  for (std::size_t r = 0; r < data.rows.size(); ++r) {
    const double b = data.workloads[std::size_t(data.rows[r].workload)].bytes;
    if (!(b > 0)) continue;
    if (b <= max_bytes) {
      f.train.push_back(r);
      kept.push_back(data.rows[r].workload);
      f.largest = std::max(f.largest, b);
    } else {
      f.test.push_back(r);
    }
  }
  std::sort(kept.begin(), kept.end());
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  std::vector<Fit> fits;
  if (kept.size() >= 2 && !f.test.empty()) fits.push_back(std::move(f));
  return evaluate([&model] { return make_model(model); }, data, std::move(fits), start);
}

namespace {

ExtrapolationValidation evaluate(const ModelFactory& make, const Dataset& data, std::vector<Fit> fits,
                                 std::chrono::steady_clock::time_point start) {
  std::vector<std::vector<ExtrapolationError>> results(fits.size());
  const FitContext context{Scheme::UnseenVolume};
  parallel::for_each_index(fits.size(), [&](std::size_t i) {
    const Fit& f = fits[i];
    auto m = make();
    m->fit(data, f.train, context);
    std::vector<double> inner = m->inner_log_errors();
    if (inner.empty()) inner = plain_inner_errors(make, data, f.train, context);
    stats::partition_for_conformal_band(inner, interval_coverage);
    for (std::size_t r : f.test) {
      const auto& o = data.rows[r];
      ExtrapolationError e;
      e.row = r;
      e.ratio = data.workloads[std::size_t(o.workload)].bytes / f.largest;
      e.cap = f.cap;
      e.measured_ms = o.time_ms;
      e.predicted_ms = m->predict_ms(data.devices[std::size_t(o.device)], data.workloads[std::size_t(o.workload)]);
      if (!(e.predicted_ms > 0)) continue;
      e.rel_error = relative_error(e.predicted_ms, e.measured_ms);
      if (inner.size() >= min_interval_errors) {
        const Interval band = interval_from_log_errors(inner, e.predicted_ms, interval_coverage);
        e.low_ms = band.low_ms, e.high_ms = band.high_ms;
      }
      results[i].push_back(e);
    }
  });

  ExtrapolationValidation out;
  out.model = make()->name();
  out.fits = fits.size();
  for (auto& r : results) out.errors.insert(out.errors.end(), r.begin(), r.end());
  out.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace

ExtrapolationValidation leave_larger_out(const std::string& model, const Dataset& data, const std::vector<double>& caps) {
  return leave_larger_out([&model] { return make_model(model); }, data, caps);
}

std::vector<std::size_t> near_ratios(const std::vector<double>& ratios, double ratio, double width) {
  std::vector<std::size_t> near;
  const double log_width = std::log(width);
  for (std::size_t i = 0; i < ratios.size(); ++i)
    if (std::abs(std::log(ratios[i] / ratio)) <= log_width) near.push_back(i);
  std::stable_sort(near.begin(), near.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(std::log(ratios[a] / ratio)) < std::abs(std::log(ratios[b] / ratio));
  });
  return near;
}

std::vector<double> log_errors_near(const ExtrapolationValidation& v, double ratio, double width) {
  std::vector<double> ratios;
  for (const auto& e : v.errors) ratios.push_back(e.ratio);
  std::vector<double> out;
  for (std::size_t i : near_ratios(ratios, ratio, width)) out.push_back(v.errors[i].log_error());
  return out;
}

ExtrapolationSummary summarize(const std::vector<ExtrapolationError>& errors, double low, double high) {
  ExtrapolationSummary b;
  b.low = low, b.high = high;
  std::vector<double> rel, logs;
  std::size_t inside = 0;
  for (const auto& e : errors) {
    if (!(e.ratio > low && e.ratio <= high)) continue;
    ++b.errors;
    rel.push_back(e.rel_error);
    logs.push_back(e.log_error());
    if (e.has_interval()) ++b.with_interval, inside += e.inside_interval();
  }
  if (!rel.empty()) b.median_rel_error = stats::median(rel), b.median_log_error = stats::median(logs);
  if (b.with_interval) b.coverage_80 = double(inside) / double(b.with_interval);
  return b;
}

}  // namespace volperf::model
