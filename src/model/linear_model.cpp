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
  if (scheme == Scheme::Lovo) return spec_.pool == P::All || spec_.pool == P::AbsorbFamily;
  return true;
}

std::string LinearModel::group_key(const Workload& w) const {
  return spec_.pool == LinearSpec::Pool::AbsorbFamily ? w.source + '\x1f' + w.family : workload_key(w);
}

std::optional<int> LinearModel::group_id(const Part& part, const Workload& w) const {
  const auto it = part.group.find(group_key(w));
  if (it == part.group.end()) return std::nullopt;
  return it->second;
}

namespace {
bool absorbing(LinearSpec::Pool pool) {
  return pool == LinearSpec::Pool::AbsorbWorkload || pool == LinearSpec::Pool::AbsorbFamily;
}
}  // namespace

std::optional<LinearModel::Part> LinearModel::fit_part(const Dataset& data, const std::vector<std::size_t>& rows,
                                                       const std::vector<std::string>& features) const {
  if (absorbing(spec_.pool) && features.empty()) return std::nullopt;
  Part part;
  part.design = Design(features, data, rows);
  if (absorbing(spec_.pool) && part.design.width() == 0) return std::nullopt;
  const DesignData dd = build(part.design, data, rows, spec_.log_time);
  OlsOptions options;
  if (absorbing(spec_.pool)) {
    for (std::size_t r : dd.rows) {
      const auto key = group_key(data.workloads[std::size_t(data.rows[r].workload)]);
      const auto [it, fresh] = part.group.emplace(key, int(part.group.size()));
      options.absorb.push_back(it->second);
    }
  }
  const auto needed = part.design.width() + (absorbing(spec_.pool) ? Eigen::Index(part.group.size()) : 1);
  if (Eigen::Index(dd.rows.size()) < needed) return std::nullopt;
  part.fit = fit_ols(dd.x, dd.y, part.design.columns(), options);
  part.tss = (dd.y.array() - dd.y.mean()).square().sum();
  return part;
}

void LinearModel::fit_features(const Dataset& data, const std::vector<std::size_t>& rows,
                               const std::vector<std::string>& features) {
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
    std::map<std::string, std::vector<std::size_t>> by_workload;
    for (std::size_t r : rows) by_workload[workload_key(data.workloads[std::size_t(data.rows[r].workload)])].push_back(r);
    for (const auto& [key, part_rows] : by_workload) add(key, fit_part(data, part_rows, features));
  } else {
    add("", fit_part(data, rows, features));
  }
  train_r2_ = tss > 0 ? 1 - rss / tss : missing;
}

void LinearModel::fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext& context) {
  std::vector<std::string> features = spec_.mandatory;
  if (!spec_.candidates.empty())
    features = forward_select(spec_.mandatory, spec_.candidates,
                              [&](const std::vector<std::string>& f) { return cv_score(data, rows, f, context.selection); })
                   .features;
  fit_features(data, rows, features);
}

double LinearModel::predict_ms(const Device& device, const Workload& workload) const {
  const auto it = parts_.find(spec_.pool == LinearSpec::Pool::PerWorkload ? workload_key(workload) : "");
  if (it == parts_.end()) return missing;
  const Part& part = it->second;
  Eigen::RowVectorXd x(part.design.width());
  if (!part.design.row(device, workload, x)) return missing;
  int group = -1;
  if (absorbing(spec_.pool)) {
    const auto id = group_id(part, workload);
    if (!id) return missing;
    group = *id;
  }
  const double value = part.fit.predict(x, group);
  return spec_.log_time ? std::exp(value) : value;
}

double LinearModel::cv_score(const Dataset& data, const std::vector<std::size_t>& rows,
                             const std::vector<std::string>& features, Scheme scheme) const {
  if (!handles(scheme) || (absorbing(spec_.pool) && features.empty())) return std::numeric_limits<double>::infinity();
  std::vector<double> measured, predicted;
  auto evaluate = [&](const std::vector<std::size_t>& part_rows) {
    const Design design(features, data, part_rows);
    const DesignData dd = build(design, data, part_rows, spec_.log_time);
    std::map<std::size_t, double> prediction;
    if (!dd.rows.empty() && (design.width() > 0 || !absorbing(spec_.pool))) {
      OlsOptions options;
      std::map<std::string, int> ids;
      if (absorbing(spec_.pool))
        for (std::size_t r : dd.rows)
          options.absorb.push_back(ids.emplace(group_key(data.workloads[std::size_t(data.rows[r].workload)]),
                                               int(ids.size())).first->second);
      std::vector<int> groups;
      for (std::size_t r : dd.rows) groups.push_back(group_of(data, r, scheme));
      const Eigen::VectorXd p = group_loo_predictions(dd.x, dd.y, groups, options);
      for (std::size_t k = 0; k < dd.rows.size(); ++k)
        prediction[dd.rows[k]] = spec_.log_time ? std::exp(p[Eigen::Index(k)]) : p[Eigen::Index(k)];
    }
    for (std::size_t r : part_rows) {
      measured.push_back(data.rows[r].time_ms);
      const auto it = prediction.find(r);
      predicted.push_back(it == prediction.end() ? missing : it->second);
    }
  };
  if (spec_.pool == LinearSpec::Pool::PerWorkload) {
    std::map<int, std::vector<std::size_t>> by_workload;
    for (std::size_t r : rows) by_workload[data.rows[r].workload].push_back(r);
    for (const auto& [w, part_rows] : by_workload) evaluate(part_rows);
  } else {
    evaluate(rows);
  }
  return median_relative_error(predicted, measured);
}

}  // namespace volperf::model
