// The linear models' inner cross-validation: the feature-set scores forward selection compares and the
// held-out predictions intervals are made of.
//
// Inside an outer fold it costs no fit per candidate feature set: the set is fitted once on every row
// of the cross-validation (PairLoo, shared by all outer folds through the FoldMemo) and each inner
// fold's predictions come from leaving the outer and the inner group out of that one fit. An outer
// fold the shortcut cannot answer (a pair pins a coefficient down) falls back to one fit of its
// training rows and the leave-one-group-out identity, and exact_refits to refits from scratch.
#include <cmath>
#include <limits>

#include "model/linear_model.hpp"
#include "model/ols_pairs.hpp"
#include "model/selection.hpp"

namespace volperf::model {

namespace {

// One feature set fitted on all rows of the cross-validation: a PairLoo per part (per workload for
// per-workload models, one otherwise).
struct PairParts {
  std::map<int, std::optional<PairLoo>> parts;  // by workload, or -1; nullopt where no fit exists
  std::vector<int> index;                        // dataset row -> its row in its part's fit, or -1
};

std::string memo_key(const std::string& model, const std::vector<std::string>& features) {
  std::string key = "pair-loo\x1f" + model;
  for (const auto& f : features) key += '\x1f' + f;
  return key;
}

}  // namespace

std::vector<int> LinearModel::absorbed_ids(const Dataset& data, const std::vector<std::size_t>& rows,
                                           std::map<std::string, int>* out) const {
  // A key per workload, not per row: ids are looked up by workload index.
  std::map<std::string, int> local;
  std::map<std::string, int>& ids = out ? *out : local;
  std::vector<int> of_workload(data.workloads.size(), -1), absorb;
  for (std::size_t r : rows) {
    int& id = of_workload[std::size_t(data.rows[r].workload)];
    if (id < 0) id = ids.emplace(group_key(data.workloads[std::size_t(data.rows[r].workload)]), int(ids.size())).first->second;
    absorb.push_back(id);
  }
  return absorb;
}

double LinearModel::cv_score(const Dataset& data, const std::vector<std::size_t>& rows,
                             const std::vector<std::string>& features, const FitContext& context) const {
  if (!handles(context.selection) || (absorbing() && features.empty())) return std::numeric_limits<double>::infinity();
  const Held held = cv_predictions(data, rows, features, context);
  return median_relative_error(held.predicted, held.measured);
}

std::optional<LinearModel::Held> LinearModel::pair_predictions(const Dataset& data, const std::vector<std::size_t>& rows,
                                                              const std::vector<std::string>& features,
                                                              const FitContext& context) const {
  if (!context.memo || !context.cv_rows || context.exact_refits || context.outer_group < 0) return std::nullopt;
  const auto& all = *context.cv_rows;
  // The rows must be the outer fold's training rows: all rows but those of the held-out group.
  std::size_t held_out = 0;
  for (std::size_t r : all) held_out += group_of(data, r, context) == context.outer_group;
  if (rows.size() + held_out != all.size()) return std::nullopt;
  const bool per_workload = spec_.pool == LinearSpec::Pool::PerWorkload;
  const auto shared = context.memo->get<PairParts>(memo_key(spec_.name, features), [&] {
    auto columns = context.memo->get<FeatureColumns>("feature-columns", [&] { return std::make_shared<FeatureColumns>(data); });
    auto pp = std::make_shared<PairParts>();
    pp->index.assign(data.rows.size(), -1);
    std::map<int, std::vector<std::size_t>> by_part;
    for (std::size_t r : all) by_part[per_workload ? data.rows[r].workload : -1].push_back(r);
    for (const auto& [key, part_rows] : by_part) {
      auto& slot = pp->parts[key];
      const Design design(features, data, part_rows);
      const DesignData dd = build(design, data, part_rows, spec_.log_time, *columns);
      if (dd.rows.empty() || (design.width() == 0 && absorbing())) continue;
      OlsOptions options;
      if (absorbing()) options.absorb = absorbed_ids(data, dd.rows);
      std::vector<int> fold;
      for (std::size_t k = 0; k < dd.rows.size(); ++k) fold.push_back(group_of(data, dd.rows[k], context)), pp->index[dd.rows[k]] = int(k);
      slot.emplace(dd.x, dd.y, fold, options);
    }
    return std::shared_ptr<const PairParts>(std::move(pp));
  });
  std::map<int, Eigen::VectorXd> predicted;  // by part, indexed like its fit's rows
  for (const auto& [key, loo] : shared->parts) {
    if (!loo) continue;
    auto& p = predicted[key];
    p = Eigen::VectorXd::Constant(loo->rows(), missing);
    if (!loo->predict_all(context.outer_group, p)) return std::nullopt;
  }
  Held held;
  // Row order as cv_predictions: by part, then as given.
  std::map<int, std::vector<std::size_t>> by_part;
  for (std::size_t r : rows) by_part[per_workload ? data.rows[r].workload : -1].push_back(r);
  for (const auto& [key, part_rows] : by_part) {
    const auto it = predicted.find(key);
    for (std::size_t r : part_rows) {
      if (group_of(data, r, context) < 0) continue;  // never held out, so never scored
      const int k = shared->index[r];
      const double value = it != predicted.end() && k >= 0 ? it->second[k] : missing;
      held.measured.push_back(data.rows[r].time_ms);
      held.predicted.push_back(spec_.log_time ? std::exp(value) : value);
    }
  }
  return held;
}

LinearModel::Held LinearModel::cv_predictions(const Dataset& data, const std::vector<std::size_t>& rows,
                                              const std::vector<std::string>& features,
                                              const FitContext& context) const {
  Held held;
  if (absorbing() && features.empty()) return held;
  if (auto fast = pair_predictions(data, rows, features, context)) return std::move(*fast);
  auto& measured = held.measured;
  auto& predicted = held.predicted;
  // Feature values are gathered from columns computed once per cross-validation, not re-derived by
  // name for every candidate feature set of every fold.
  std::shared_ptr<const FeatureColumns> columns;
  if (context.memo && !context.exact_refits)
    columns = context.memo->get<FeatureColumns>("feature-columns", [&] { return std::make_shared<FeatureColumns>(data); });
  auto evaluate = [&](const std::vector<std::size_t>& part_rows) {
    const Design design(features, data, part_rows);
    const DesignData dd = columns ? build(design, data, part_rows, spec_.log_time, *columns)
                                  : build(design, data, part_rows, spec_.log_time);
    Eigen::VectorXd p;  // by position in dd.rows, which keeps part_rows' order
    if (!dd.rows.empty() && (design.width() > 0 || !absorbing())) {
      OlsOptions options;
      if (absorbing()) options.absorb = absorbed_ids(data, dd.rows);
      std::vector<int> groups;
      for (std::size_t r : dd.rows) groups.push_back(group_of(data, r, context));
      p = context.exact_refits ? group_refit_predictions(dd.x, dd.y, groups, options)
                               : group_loo_predictions(dd.x, dd.y, groups, options);
    }
    std::size_t k = 0;
    for (std::size_t r : part_rows) {
      const bool fitted = k < dd.rows.size() && dd.rows[k] == r && p.size();
      const double value = fitted ? p[Eigen::Index(k)] : missing;
      k += k < dd.rows.size() && dd.rows[k] == r;
      if (group_of(data, r, context) < 0) continue;  // never held out, so never scored
      measured.push_back(data.rows[r].time_ms);
      predicted.push_back(fitted && spec_.log_time ? std::exp(value) : value);
    }
  };
  if (spec_.pool == LinearSpec::Pool::PerWorkload) {
    std::map<int, std::vector<std::size_t>> by_workload;
    for (std::size_t r : rows) by_workload[data.rows[r].workload].push_back(r);
    for (const auto& [w, part_rows] : by_workload) evaluate(part_rows);
  } else {
    evaluate(rows);
  }
  return held;
}

}  // namespace volperf::model
