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
// per-workload models, one otherwise), and what each outer fold's call would otherwise recompute
// from the rows: their groups, parts and order.
struct PairParts {
  std::vector<std::optional<PairLoo>> parts;  // by part in key order; nullopt where no fit exists
  std::vector<int> index;                     // dataset row -> its row in its part's fit, or -1
  std::vector<int> part;                      // dataset row -> its part
  std::vector<std::size_t> ordered;           // the scored rows of the cross-validation by part, then as given
  std::vector<int> group;                     // dataset row -> group_of
  std::map<int, std::size_t> group_rows;      // rows of each group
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
  const bool per_workload = spec_.pool == LinearSpec::Pool::PerWorkload;
  const auto shared = context.memo->get<PairParts>(memo_key(spec_.name, features), [&] {
    auto columns = context.memo->get<FeatureColumns>("feature-columns", [&] { return std::make_shared<FeatureColumns>(data); });
    auto pp = std::make_shared<PairParts>();
    pp->index.assign(data.rows.size(), -1);
    pp->part.assign(data.rows.size(), -1);
    pp->group.assign(data.rows.size(), -1);
    std::map<int, std::vector<std::size_t>> by_part;
    for (std::size_t r : all) {
      by_part[per_workload ? data.rows[r].workload : -1].push_back(r);
      ++pp->group_rows[pp->group[r] = group_of(data, r, context)];
    }
    for (const auto& [key, part_rows] : by_part) {
      const int ordinal = int(pp->parts.size());
      auto& slot = pp->parts.emplace_back();
      for (std::size_t r : part_rows) {
        pp->part[r] = ordinal;
        if (pp->group[r] >= 0) pp->ordered.push_back(r);  // never held out, so never scored
      }
      const Design design(features, data, part_rows);
      const DesignData dd = build(design, data, part_rows, spec_.log_time, *columns);
      if (dd.rows.empty() || (design.width() == 0 && absorbing())) continue;
      OlsOptions options;
      if (absorbing()) options.absorb = absorbed_ids(data, dd.rows);
      std::vector<int> fold;
      for (std::size_t k = 0; k < dd.rows.size(); ++k) fold.push_back(pp->group[dd.rows[k]]), pp->index[dd.rows[k]] = int(k);
      slot.emplace(dd.x, dd.y, fold, options);
    }
    return std::shared_ptr<const PairParts>(std::move(pp));
  });
  // The rows must be the outer fold's training rows: all rows but those of the held-out group.
  const auto out = shared->group_rows.find(context.outer_group);
  if (rows.size() + (out == shared->group_rows.end() ? 0 : out->second) != all.size()) return std::nullopt;
  std::vector<Eigen::VectorXd> predicted(shared->parts.size());  // by part, indexed like its fit's rows
  for (std::size_t k = 0; k < shared->parts.size(); ++k) {
    const auto& loo = shared->parts[k];
    if (!loo) continue;
    predicted[k] = Eigen::VectorXd::Constant(loo->rows(), missing);
    if (!loo->predict_all(context.outer_group, predicted[k])) return std::nullopt;
  }
  Held held;
  held.measured.reserve(shared->ordered.size());
  held.predicted.reserve(shared->ordered.size());
  // Row order as cv_predictions: by part, then as given (rows are `all` less the outer group's).
  for (std::size_t r : shared->ordered) {
    if (shared->group[r] == context.outer_group) continue;
    const Eigen::VectorXd& p = predicted[std::size_t(shared->part[r])];
    const int k = shared->index[r];
    const double value = p.size() && k >= 0 ? p[k] : missing;
    held.measured.push_back(data.rows[r].time_ms);
    held.predicted.push_back(spec_.log_time ? std::exp(value) : value);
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
