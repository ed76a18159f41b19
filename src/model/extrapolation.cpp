#include "model/extrapolation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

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
  std::atomic<std::size_t> next{0};
  std::mutex failure_mutex;
  std::exception_ptr failure;
  const FitContext context{Scheme::UnseenVolume};
  auto worker = [&] {
    for (std::size_t i; (i = next++) < fits.size();) {
      try {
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
      } catch (...) {
        std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = fits.size();
        return;
      }
    }
  };
  const std::size_t threads = std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), std::max<std::size_t>(fits.size(), 1));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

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

std::vector<double> log_errors_near(const ExtrapolationValidation& v, double ratio, double width) {
  struct Near {
    double distance, log_error;
  };
  std::vector<Near> near;
  const double log_width = std::log(width);
  for (const auto& e : v.errors) {
    const double d = std::abs(std::log(e.ratio) - std::log(ratio));
    if (d <= log_width) near.push_back({d, std::log(e.measured_ms / e.predicted_ms)});
  }
  std::sort(near.begin(), near.end(), [](const Near& a, const Near& b) { return a.distance < b.distance; });
  std::vector<double> out;
  for (const auto& n : near) out.push_back(n.log_error);
  return out;
}

}  // namespace volperf::model
