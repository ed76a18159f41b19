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

#include "core/stats.hpp"
#include "model/linear_model.hpp"
#include "model/ols_pairs.hpp"
#include "model/selection.hpp"

namespace volperf::model {

// One feature set fitted on all rows of the cross-validation: a PairLoo per part (per workload for
// per-workload models, one otherwise), and what each outer fold's call would otherwise recompute from
// the rows: each fitted row's group and measured time, and the scored rows without a fitted value.
// The rows keep their order: a design with exactly repeated columns (gpu * log_bw and log_bw on
// GPU-only data) gets its rank from rounding, which another order would change.
struct LinearModel::PairParts {
  struct Fit {
    std::optional<PairLoo> loo;    // nullopt where no fit exists
    std::vector<int> group;        // by fitted row: its group (group_of; negative: never scored)
    std::vector<double> measured;  // by fitted row: its time in ms
  };
  std::vector<Fit> parts;                          // by part in key order
  std::vector<std::pair<int, double>> unfitted;    // group and time of the scored rows no fit predicts
  std::map<int, std::size_t> group_rows;           // rows of each group
};

namespace {

// Features first: the memo's map compares keys of a hundred feature sets on every look-up, and they
// differ there, not in the prefix they would otherwise share.
std::string memo_key(const std::string& model, const std::vector<std::string>& features) {
  std::string key;
  for (const auto& f : features) key += f + '\x1f';
  return key + "pair-loo\x1f" + model;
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

// The shared fit of a feature set on every row of the cross-validation (made once, by the first fold
// that asks).
std::shared_ptr<const LinearModel::PairParts> LinearModel::pair_parts(const Dataset& data, const std::vector<std::string>& features,
                                                    const FitContext& context) const {
  return context.memo->get<PairParts>(memo_key(spec_.name, features), [&] {
    const auto& all = *context.cv_rows;
    const bool per_workload = spec_.pool == LinearSpec::Pool::PerWorkload;
    auto columns = context.memo->get<FeatureColumns>("feature-columns", [&] { return std::make_shared<FeatureColumns>(data); });
    auto pp = std::make_shared<PairParts>();
    std::vector<int> group(data.rows.size(), -1);
    std::map<int, std::vector<std::size_t>> by_part;
    for (std::size_t r : all) {
      by_part[per_workload ? data.rows[r].workload : -1].push_back(r);
      ++pp->group_rows[group[r] = group_of(data, r, context)];
    }
    for (const auto& [key, part_rows] : by_part) {
      auto& fit = pp->parts.emplace_back();
      const Design design(features, data, part_rows);
      const DesignData dd = build(design, data, part_rows, spec_.log_time, *columns);
      const bool fitted = !dd.rows.empty() && (design.width() > 0 || !absorbing());
      std::size_t k = 0;  // dd.rows keeps part_rows' order
      for (std::size_t r : part_rows) {
        const bool in_fit = k < dd.rows.size() && dd.rows[k] == r;
        k += in_fit;
        if (fitted && in_fit) continue;
        if (group[r] >= 0) pp->unfitted.emplace_back(group[r], data.rows[r].time_ms);
      }
      if (!fitted) continue;
      OlsOptions options;
      if (absorbing()) options.absorb = absorbed_ids(data, dd.rows);
      for (std::size_t r : dd.rows) fit.group.push_back(group[r]), fit.measured.push_back(data.rows[r].time_ms);
      fit.loo.emplace(dd.x, dd.y, fit.group, options);
    }
    return std::shared_ptr<const PairParts>(std::move(pp));
  });
}

bool LinearModel::adds_no_column(const Dataset& data, const std::vector<std::string>& features,
                                 const FitContext& context) const {
  if (!context.memo || !context.cv_rows || context.exact_refits || context.outer_group < 0 || features.empty())
    return false;
  const std::vector<std::string> before(features.begin(), features.end() - 1);
  if (absorbing() && before.empty()) return false;  // no fit to compare with
  const auto with = pair_parts(data, features, context), without = pair_parts(data, before, context);
  if (with->parts.size() != without->parts.size()) return false;
  for (std::size_t k = 0; k < with->parts.size(); ++k) {
    const auto &a = with->parts[k].loo, &b = without->parts[k].loo;
    if (a.has_value() != b.has_value() || (a && (a->rank() != b->rank() || a->rows() != b->rows()))) return false;
  }
  return true;
}

double LinearModel::cv_score(const Dataset& data, const std::vector<std::size_t>& rows,
                             const std::vector<std::string>& features, const FitContext& context) const {
  if (!handles(context.selection) || (absorbing() && features.empty())) return std::numeric_limits<double>::infinity();
  // The shortcut's scores (most of a nested cross-validation's work): its values straight into
  // relative errors, without a Held per candidate feature set.
  thread_local std::vector<double> errors, unused;
  if (pair_values(data, rows, features, context, errors, unused, true))
    return errors.empty() ? std::numeric_limits<double>::infinity() : stats::median(errors);
  const Held held = cv_predictions(data, rows, features, context);
  return median_relative_error(held.predicted, held.measured);
}

std::optional<LinearModel::Held> LinearModel::pair_predictions(const Dataset& data, const std::vector<std::size_t>& rows,
                                                              const std::vector<std::string>& features,
                                                              const FitContext& context) const {
  Held held;
  if (!pair_values(data, rows, features, context, held.predicted, held.measured)) return std::nullopt;
  if (spec_.log_time)
    for (double& p : held.predicted) p = std::exp(p);
  return held;
}

bool LinearModel::pair_values(const Dataset& data, const std::vector<std::size_t>& rows,
                              const std::vector<std::string>& features, const FitContext& context,
                              std::vector<double>& values, std::vector<double>& measured, bool errors) const {
  if (!context.memo || !context.cv_rows || context.exact_refits || context.outer_group < 0) return false;
  const auto& all = *context.cv_rows;
  const auto shared = pair_parts(data, features, context);
  // The rows must be the outer fold's training rows: all rows but those of the held-out group.
  const auto out = shared->group_rows.find(context.outer_group);
  if (rows.size() + (out == shared->group_rows.end() ? 0 : out->second) != all.size()) return false;
  thread_local Eigen::VectorXd predicted;
  values.clear();
  measured.clear();
  for (const auto& fit : shared->parts) {
    if (!fit.loo) continue;
    predicted.setConstant(fit.loo->rows(), missing);
    if (!fit.loo->predict_all(context.outer_group, predicted)) return false;
    for (Eigen::Index k = 0; k < predicted.size(); ++k) {
      const int g = fit.group[std::size_t(k)];
      if (g < 0 || g == context.outer_group) continue;  // never held out, or the outer fold's
      if (errors) {
        const double p = predicted[k];
        values.push_back(relative_error(spec_.log_time ? std::exp(p) : p, fit.measured[std::size_t(k)]));
      } else {
        values.push_back(predicted[k]);
        measured.push_back(fit.measured[std::size_t(k)]);
      }
    }
  }
  for (const auto& [g, ms] : shared->unfitted) {
    if (g == context.outer_group) continue;
    values.push_back(errors ? relative_error(missing, ms) : missing);
    if (!errors) measured.push_back(ms);
  }
  return true;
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
