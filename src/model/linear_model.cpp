#include "model/linear_model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "model/selection.hpp"

namespace volperf::model {

std::string workload_key(const Workload& w) { return w.source + '\x1f' + w.name; }

std::vector<std::string> LinearModel::feature_set() const {
  auto all = spec_.mandatory;
  all.insert(all.end(), spec_.candidates.begin(), spec_.candidates.end());
  return all;
}

bool LinearModel::handles(Scheme scheme) const {
  using P = LinearSpec::Pool;
  if (scheme == Scheme::UnseenVolume) return spec_.pool == P::All || spec_.pool == P::AbsorbFamily;
  return true;  // Transfer: a per-workload fit sees the held-out workload on the source devices only
}

std::string LinearModel::group_key(const Workload& w) const {
  return spec_.pool == LinearSpec::Pool::AbsorbFamily ? w.source + '\x1f' + w.family : workload_key(w);
}

std::optional<int> LinearModel::group_id(const Part& part, const Workload& w) const {
  const auto it = part.group.find(group_key(w));
  if (it == part.group.end()) return std::nullopt;
  return it->second;
}

std::optional<LinearModel::Part> LinearModel::fit_part(const Dataset& data, const std::vector<std::size_t>& rows,
                                                       const std::vector<std::string>& features,
                                                       const FeatureColumns* columns) const {
  if (absorbing() && features.empty()) return std::nullopt;
  Part part;
  part.design = Design(features, data, rows);
  if (absorbing() && part.design.width() == 0) return std::nullopt;
  const DesignData dd = columns ? build(part.design, data, rows, spec_.log_time, *columns)
                                : build(part.design, data, rows, spec_.log_time);
  OlsOptions options;
  options.diagnostics = false;  // predictions need the coefficients only
  if (absorbing()) options.absorb = absorbed_ids(data, dd.rows, &part.group);
  const auto needed = part.design.width() + (absorbing() ? Eigen::Index(part.group.size()) : 1);
  if (Eigen::Index(dd.rows.size()) < needed) return std::nullopt;
  part.fit = fit_ols(dd.x, dd.y, part.design.columns(), options);
  part.tss = (dd.y.array() - dd.y.mean()).square().sum();
  return part;
}

void LinearModel::fit_features(const Dataset& data, const std::vector<std::size_t>& rows,
                               const std::vector<std::string>& features) {
  fit_features(data, rows, features, nullptr);
}

void LinearModel::fit_features(const Dataset& data, const std::vector<std::size_t>& rows,
                               const std::vector<std::string>& features, const FeatureColumns* columns) {
  kept_ = features;
  parts_.clear();
  double rss = 0, tss = 0;
  auto add = [&](const std::string& key, std::optional<Part> part) {
    if (!part) return;
    rss += part->fit.residuals.squaredNorm();
    tss += part->tss;
    parts_.emplace(key, std::move(*part));
  };
  if (spec_.pool == LinearSpec::Pool::PerWorkload) {
    // Rows by workload index, parts in key order (a key per workload, not per row).
    std::map<int, std::vector<std::size_t>> by_index;
    for (std::size_t r : rows) by_index[data.rows[r].workload].push_back(r);
    std::map<std::string, const std::vector<std::size_t>*> by_workload;
    for (const auto& [w, part_rows] : by_index) by_workload.emplace(workload_key(data.workloads[std::size_t(w)]), &part_rows);
    for (const auto& [key, part_rows] : by_workload) add(key, fit_part(data, *part_rows, features, columns));
  } else {
    add("", fit_part(data, rows, features, columns));
  }
  train_r2_ = tss > 0 ? 1 - rss / tss : missing;
}

void LinearModel::fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext& context) {
  std::vector<std::string> features = spec_.mandatory;
  if (!spec_.candidates.empty())
    features = forward_select(spec_.mandatory, spec_.candidates,
                              [&](const std::vector<std::string>& f) {
                                // A redundant last feature scores as its prefix, which the path already
                                // has; +inf instead picks the same path (forward_select's tie rule).
                                return adds_no_column(data, f, context) ? std::numeric_limits<double>::infinity()
                                                                        : cv_score(data, rows, f, context);
                              },
                              6, 0.002,
                              first_candidate(context, spec_.candidates.size()))
                   .features;
  std::shared_ptr<const FeatureColumns> columns;
  if (context.memo && !context.exact_refits)
    columns = context.memo->get<FeatureColumns>("feature-columns", [&] { return std::make_shared<FeatureColumns>(data); });
  fit_features(data, rows, features, columns.get());
  inner_errors_.clear();
  if (context.intervals && handles(context.selection)) {
    const Held held = cv_predictions(data, rows, features, context);
    inner_errors_ = log_errors(held.predicted, held.measured);
  }
}

double LinearModel::predict_ms(const Device& device, const Workload& workload) const {
  const auto it = parts_.find(spec_.pool == LinearSpec::Pool::PerWorkload ? workload_key(workload) : "");
  if (it == parts_.end()) return missing;
  const Part& part = it->second;
  Eigen::RowVectorXd x(part.design.width());
  if (!part.design.row(device, workload, x)) return missing;
  int group = -1;
  if (absorbing()) {
    const auto id = group_id(part, workload);
    if (!id) return missing;
    group = *id;
  }
  const double value = part.fit.predict(x, group);
  return spec_.log_time ? std::exp(value) : value;
}

}  // namespace volperf::model
