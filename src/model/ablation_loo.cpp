// The unseen-GPU ablation's cross-validations without a fit per fold. Its models are per-workload OLS
// fits of fixed features, and a fold leaves out one GPU, which has one row in each workload's fit:
// so each workload is fitted once, and the fold's prediction (y_i - e_i / (1 - h_ii)), residual sum of
// squares (RSS - e_i^2 / (1 - h_ii)) and total sum of squares come from the row-deletion identities.
// A row the fit cannot do without (h_ii ~ 1) is refitted.
#include "model/ablation_loo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "core/stats.hpp"
#include "model/features.hpp"
#include "model/selection.hpp"

namespace volperf::model {
namespace {

constexpr double pinned = 1e-8;  // 1 - h_ii below this: refit (as loo_predictions does)

struct PartFit {
  std::vector<std::size_t> rows;  // dataset rows of the fit (features present), in order
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  OlsFit fit;
  double rss = 0, tss = 0, sum = 0;
  bool usable = false;  // enough rows for a fit without one of them
  Eigen::Index needed = 0;
};

double mean_free_tss(const Eigen::VectorXd& y) { return (y.array() - y.mean()).square().sum(); }

}  // namespace

std::optional<FoldRun> unseen_gpu_ablation_folds(const Dataset& data, const LinearSpec& spec) {
  if (spec.pool != LinearSpec::Pool::PerWorkload || !spec.candidates.empty()) return std::nullopt;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::size_t> all(data.rows.size());
  for (std::size_t r = 0; r < all.size(); ++r) all[r] = r;
  const Design design(spec.mandatory, data, all);
  if (design.columns() != spec.mandatory) return std::nullopt;  // categorical levels depend on the rows
  FitContext context{Scheme::UnseenGpu};
  // Parts by workload key (as LinearModel::fit_features keys them), rows in dataset order.
  std::map<int, std::vector<std::size_t>> by_index;
  for (std::size_t r : all) by_index[data.rows[r].workload].push_back(r);
  std::vector<PartFit> parts;
  std::vector<int> slot(data.rows.size(), -1);  // dataset row -> its row in its part's fit
  std::vector<int> part_of(data.rows.size(), -1);
  for (const auto& [w, rows] : by_index) {
    PartFit p;
    const DesignData dd = build(design, data, rows, spec.log_time);
    p.rows = dd.rows, p.x = dd.x, p.y = dd.y;
    p.needed = design.width() + 1;
    std::map<int, int> per_group;
    for (std::size_t r : p.rows)
      if (++per_group[group_of(data, r, context)] > 1) return std::nullopt;  // a GPU with two rows: no single-row identity
    p.usable = Eigen::Index(p.rows.size()) - 1 >= p.needed;
    if (p.usable) {
      p.fit = fit_ols(p.x, p.y, design.columns());  // with leverage
      p.rss = p.fit.residuals.squaredNorm();
      p.tss = mean_free_tss(p.y);
      p.sum = p.y.sum();
    }
    for (std::size_t k = 0; k < p.rows.size(); ++k) slot[p.rows[k]] = int(k), part_of[p.rows[k]] = int(parts.size());
    parts.push_back(std::move(p));
  }
  // The fit of a part without row k: the identities, or a refit where the row pins a coefficient.
  struct Without {
    double prediction, rss, tss;
  };
  auto without = [&](const PartFit& p, Eigen::Index k) -> Without {
    const double h = p.fit.leverage[k], e = p.fit.residuals[k];
    const double n = double(p.rows.size()), y = p.y[k], mean = p.sum / n;
    if (1 - h > pinned)
      return {y - e / (1 - h), p.rss - e * e / (1 - h), p.tss - (y - mean) * (y - mean) * n / (n - 1)};
    Eigen::MatrixXd x(p.x.rows() - 1, p.x.cols());
    Eigen::VectorXd yy(x.rows());
    for (Eigen::Index i = 0, j = 0; i < p.x.rows(); ++i)
      if (i != k) x.row(j) = p.x.row(i), yy[j++] = p.y[i];
    OlsOptions o;
    o.diagnostics = false;
    const OlsFit f = fit_ols(x, yy, design.columns(), o);
    return {f.predict(p.x.row(k)), f.residuals.squaredNorm(), mean_free_tss(yy)};
  };

  std::map<int, std::vector<std::size_t>> groups;  // the folds, as run_folds makes them
  for (std::size_t r : all) groups[group_of(data, r, context)].push_back(r);
  FoldRun run;
  for (const auto& [group, test] : groups) {
    FoldInfo info;
    info.held_out = data.devices[std::size_t(group)].name;
    info.kept = spec.mandatory;
    double rss = 0, tss = 0;
    std::vector<double> predicted(test.size(), missing), measured;
    std::vector<char> touched(parts.size(), 0);
    for (std::size_t t = 0; t < test.size(); ++t) {
      const std::size_t r = test[t];
      measured.push_back(data.rows[r].time_ms);
      const int part = part_of[r];
      if (part < 0 || slot[r] < 0) continue;
      const PartFit& p = parts[std::size_t(part)];
      touched[std::size_t(part)] = 1;
      if (!p.usable) continue;  // too few rows without this one: no fit, no prediction
      const Without w = without(p, slot[r]);
      rss += w.rss, tss += w.tss;
      predicted[t] = spec.log_time ? std::exp(w.prediction) : w.prediction;
    }
    for (std::size_t k = 0; k < parts.size(); ++k)  // parts the GPU has no row in: fitted on all their rows
      if (!touched[k] && parts[k].usable) rss += parts[k].rss, tss += parts[k].tss;
    for (std::size_t k = 0; k < parts.size(); ++k)
      if (!touched[k] && !parts[k].usable && Eigen::Index(parts[k].rows.size()) >= parts[k].needed) return std::nullopt;
    info.train_r2 = tss > 0 ? 1 - rss / tss : missing;
    info.test_r2 = held_out_r2(predicted, measured, false);
    std::vector<double> errors;
    for (std::size_t t = 0; t < test.size(); ++t) {
      HeldOutPrediction p{test[t], measured[t], predicted[t], missing, missing, missing};
      if (std::isfinite(p.predicted_ms)) p.rel_error = relative_error(p.predicted_ms, p.measured_ms), errors.push_back(p.rel_error);
      run.predictions.push_back(p);
    }
    if (!errors.empty()) info.median_rel_error = stats::median(errors);
    run.folds.push_back(std::move(info));
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  for (auto& f : run.folds) f.fit_ms = ms / double(run.folds.size());
  return run;
}

}  // namespace volperf::model
