// work-rates: the work-based unseen-volume model. On one device a frame costs a launch, a cost per ray
// and a cost per sample, and a sample costs more once the bricks the rays touch no longer fit the
// device's caches:
//   t = launch + per_ray x rays + per_sample x samples + per_level x samples x log2(working set / 1 KiB)
//       + per_uncached_sample x samples x [working set > W]
// with every rate >= 0 (the project's NNLS), so a time is never negative. The work (rays, samples,
// working set) is the kernel's count for collected volumes and the brick-grid estimate for a volume that
// was never rendered. Fitted per device on the training volumes only; the terms, and the cache size W
// (between two training volumes' working sets), are chosen by forward selection scored by nested
// leave-one-volume-out cross-validation on the training volumes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "model/model_impl.hpp"
#include "model/nnls.hpp"
#include "core/stats.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace {

struct Point {
  std::string workload;
  double rays, samples, working_set, ms;
};

bool has_work(const Workload& w) { return std::isfinite(w.rays) && std::isfinite(w.samples) && w.rays >= 0 && w.samples >= 0; }

// "rays", "samples", "samples*log_ws" (samples x log2 of the working set in KiB, 0 below 1 KiB: a sample
// costs more the more cache levels its bricks spill over, each level a multiple larger than the last) or
// "samples_uncached>W" (the samples of scenes whose working set exceeds W bytes). Every term is >= 0.
double term_value(const std::string& term, double rays, double samples, double working_set) {
  if (term == "rays") return rays;
  if (term == "samples") return samples;
  if (term == "samples*log_ws")
    return std::isfinite(working_set) ? samples * std::log2(std::max(working_set, 1024.0) / 1024.0)
                                      : std::numeric_limits<double>::quiet_NaN();
  const auto gt = term.find('>');
  if (gt == std::string::npos) throw std::invalid_argument("work-rates: unknown term '" + term + "'");
  if (!std::isfinite(working_set)) return std::numeric_limits<double>::quiet_NaN();
  return working_set > std::stod(term.substr(gt + 1)) ? samples : 0.0;
}

struct Rates {
  Eigen::VectorXd coefficients;  // launch, then one per term; empty when there was nothing to fit
  bool converged = true;
};

Rates fit_rates(const std::vector<const Point*>& points, const std::vector<std::string>& terms) {
  Rates r;
  const Eigen::Index n = Eigen::Index(points.size()), k = Eigen::Index(terms.size()) + 1;
  if (n == 0) return r;
  Eigen::MatrixXd a(n, k);
  Eigen::VectorXd y(n);
  std::vector<std::string> names = {"launch"};
  names.insert(names.end(), terms.begin(), terms.end());
  for (Eigen::Index i = 0; i < n; ++i) {
    const Point& p = *points[std::size_t(i)];
    a(i, 0) = 1.0;
    for (Eigen::Index j = 1; j < k; ++j) {
      const double v = term_value(terms[std::size_t(j - 1)], p.rays, p.samples, p.working_set);
      a(i, j) = std::isfinite(v) ? v : 0.0;
    }
    y[i] = p.ms;
  }
  const NnlsFit fit = fit_nnls(a, y, names);
  r.coefficients = fit.coefficients;
  r.converged = fit.converged;
  return r;
}

double predict_rates(const Rates& r, const std::vector<std::string>& terms, double rays, double samples, double ws) {
  if (r.coefficients.size() == 0) return missing;
  double t = r.coefficients[0];
  for (std::size_t j = 0; j < terms.size(); ++j) {
    const double v = term_value(terms[j], rays, samples, ws);
    if (!std::isfinite(v)) return missing;
    t += r.coefficients[Eigen::Index(j + 1)] * v;
  }
  return t;
}

class WorkRates : public Model {
 public:
  std::string name() const override { return "work-rates"; }
  std::string description() const override {
    return "per device t = launch + per-ray x rays + per-sample x samples (+ per-sample x log2 working set, + per-sample "
           "beyond a cache size), "
           "rates >= 0 by NNLS on the counted work of the other volumes; terms by nested leave-one-volume-out CV";
  }
  std::vector<std::string> feature_set() const override { return {"rays", "samples", "working_set"}; }
  bool handles(Scheme scheme) const override { return scheme == Scheme::Lovo; }

  void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext&) override {
    cells_.clear();
    rates_.clear();
    std::set<double> sets;
    for (std::size_t r : rows) {
      const auto& o = data.rows[r];
      const Workload& w = data.workloads[std::size_t(o.workload)];
      if (!has_work(w)) continue;
      cells_[data.devices[std::size_t(o.device)].key].push_back({w.name + '\x1f' + w.source, w.rays, w.samples, w.working_set, o.time_ms});
      if (std::isfinite(w.working_set)) sets.insert(w.working_set);
    }
    // Cache sizes to try: half-way (geometrically) between consecutive training working sets.
    std::vector<std::string> candidates = {"rays", "samples", "samples*log_ws"};
    for (auto it = sets.begin(); it != sets.end() && std::next(it) != sets.end(); ++it)
      candidates.push_back("samples_uncached>" + std::to_string(std::llround(std::sqrt(std::max(1.0, *it) * *std::next(it)))));
    const Selection chosen = forward_select({}, candidates, [&](const std::vector<std::string>& t) { return score(t); }, 3);
    terms_ = chosen.features;
    converged_ = true;
    for (const auto& [key, points] : cells_) {
      rates_[key] = fit_rates(pointers(points, ""), terms_);
      converged_ = converged_ && rates_[key].converged;
    }
    train_r2_ = in_sample_r2();
  }

  double predict_ms(const Device& device, const Workload& workload) const override {
    const auto it = rates_.find(device.key);
    if (it == rates_.end() || !has_work(workload)) return missing;
    return predict_rates(it->second, terms_, workload.rays, workload.samples, workload.working_set);
  }
  std::vector<std::string> kept_features() const override {
    std::vector<std::string> out = {"launch"};
    out.insert(out.end(), terms_.begin(), terms_.end());
    if (!converged_) out.push_back("(nnls not converged)");
    return out;
  }
  double train_r2() const override { return train_r2_; }

 private:
  static std::vector<const Point*> pointers(const std::vector<Point>& points, const std::string& exclude) {
    std::vector<const Point*> out;
    for (const auto& p : points)
      if (p.workload != exclude) out.push_back(&p);
    return out;
  }

  // Leave-one-volume-out inside the training data: each point predicted from its device's other volumes.
  double score(const std::vector<std::string>& terms) const {
    std::vector<double> predicted, measured;
    for (const auto& [key, points] : cells_)
      for (const auto& p : points) {
        predicted.push_back(predict_rates(fit_rates(pointers(points, p.workload), terms), terms, p.rays, p.samples, p.working_set));
        measured.push_back(p.ms);
      }
    return median_relative_error(predicted, measured);
  }

  double in_sample_r2() const {
    std::vector<double> fitted, measured;
    for (const auto& [key, points] : cells_)
      for (const auto& p : points) {
        fitted.push_back(predict_rates(rates_.at(key), terms_, p.rays, p.samples, p.working_set));
        measured.push_back(p.ms);
      }
    return stats::r_squared(measured, fitted);
  }

  std::map<std::string, std::vector<Point>> cells_;  // by device key
  std::map<std::string, Rates> rates_;
  std::vector<std::string> terms_;
  bool converged_ = true;
  double train_r2_ = missing;
};

}  // namespace

std::unique_ptr<Model> make_work_rates() { return std::make_unique<WorkRates>(); }

}  // namespace volperf::model
