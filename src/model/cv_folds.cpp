// The outer folds of a cross-validation, run on every core, each with its 80 % interval from the
// errors of its own inner cross-validation (the training rows only).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/log.hpp"
#include "core/parallel.hpp"
#include "core/progress.hpp"
#include "core/stats.hpp"
#include "model/predictor.hpp"
#include "model/selection.hpp"
#include "model/validate.hpp"

namespace volperf::model {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Transfer: only the rows of the two device types take part.
bool takes_part(const Dataset& data, std::size_t row, const FitContext& c) {
  if (c.selection != Scheme::Transfer) return true;
  const auto& type = data.devices[std::size_t(data.rows[row].device)].device_type;
  return type == c.from_type || type == c.to_type;
}

struct Fold {
  int group = 0;
  std::vector<std::size_t> train, test;
};

std::vector<Fold> make_folds(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext& c) {
  std::map<int, std::vector<std::size_t>> groups;
  for (std::size_t r : rows) groups[group_of(data, r, c)].push_back(r);
  std::vector<Fold> folds;
  for (const auto& [group, test] : groups) {
    if (group < 0) continue;  // never held out (Transfer: the source devices)
    Fold f{group, {}, test};
    for (std::size_t r : rows)
      if (group_of(data, r, c) != group) f.train.push_back(r);
    folds.push_back(std::move(f));
  }
  return folds;
}

double median_of_finite(std::vector<double> v);

}  // namespace

std::vector<double> plain_inner_errors(const ModelFactory& make, const Dataset& data,
                                       const std::vector<std::size_t>& train, const FitContext& c) {
  std::vector<double> predicted, measured;
  for (const Fold& f : make_folds(data, train, c)) {
    auto m = make();
    m->fit(data, f.train, c);
    for (std::size_t r : f.test) {
      const auto& o = data.rows[r];
      predicted.push_back(m->predict_ms(data.devices[std::size_t(o.device)], data.workloads[std::size_t(o.workload)]));
      measured.push_back(o.time_ms);
    }
  }
  return log_errors(predicted, measured);
}

namespace {

struct FoldResult {
  FoldInfo info;
  std::vector<HeldOutPrediction> predictions;
};

FoldResult run_one(const ModelFactory& make, const Dataset& data, const Fold& fold, const FitContext& c,
                   bool applicable, const std::string& held_out = "") {
  FoldResult out;
  const auto& device = data.devices[std::size_t(std::max(fold.group, 0))];
  out.info.held_out = fold.group < 0                        ? held_out
                      : c.selection == Scheme::UnseenGpu ? (c.by_architecture && !device.architecture.empty()
                                                                ? device.architecture
                                                                : device.name)
                                                         : data.workloads[std::size_t(fold.group)].name;
  const auto start = Clock::now();
  std::vector<double> predicted(fold.test.size(), missing), inner;
  if (applicable) {
    auto model = make();
    FitContext outer = c;  // the model's inner folds may be answered from a fit of all rows
    outer.outer_group = fold.group;
    model->fit(data, fold.train, outer);
    out.info.kept = model->kept_features();
    out.info.train_r2 = model->train_r2();
    for (std::size_t k = 0; k < fold.test.size(); ++k) {
      const auto& o = data.rows[fold.test[k]];
      predicted[k] = model->predict_ms(data.devices[std::size_t(o.device)], data.workloads[std::size_t(o.workload)]);
    }
    if (c.intervals) {
      inner = model->inner_log_errors();
      if (inner.empty()) inner = plain_inner_errors(make, data, fold.train, c);
    }
    // The band reads two order statistics of the inner errors: in place, not a sort of thousands.
    stats::partition_for_conformal_band(inner, interval_coverage);
  }
  out.info.fit_ms = ms_since(start);
  out.info.inner_errors = inner.size();
  const bool enough = inner.size() >= min_interval_errors;
  std::vector<double> measured, errors;
  for (std::size_t k = 0; k < fold.test.size(); ++k) {
    HeldOutPrediction p{fold.test[k], data.rows[fold.test[k]].time_ms, predicted[k], missing, missing, missing};
    if (std::isfinite(p.predicted_ms)) p.rel_error = relative_error(p.predicted_ms, p.measured_ms);
    if (enough) {
      const Interval i = interval_from_log_errors(inner, p.predicted_ms, interval_coverage);
      p.low_ms = i.low_ms, p.high_ms = i.high_ms;
    }
    measured.push_back(p.measured_ms);
    errors.push_back(p.rel_error);
    out.predictions.push_back(p);
  }
  out.info.test_r2 = held_out_r2(predicted, measured, false);
  out.info.median_rel_error = median_of_finite(errors);
  return out;
}

double median_of_finite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  return v.empty() ? missing : stats::median(std::move(v));
}

}  // namespace

double held_out_r2(const std::vector<double>& predicted, const std::vector<double>& measured, bool logs) {
  std::vector<double> m, p;  // the rows with a prediction (a positive one in log space)
  for (std::size_t i = 0; i < measured.size(); ++i) {
    if (!std::isfinite(predicted[i]) || (logs && predicted[i] <= 0)) continue;
    m.push_back(logs ? std::log(measured[i]) : measured[i]);
    p.push_back(logs ? std::log(predicted[i]) : predicted[i]);
  }
  return m.size() < 2 ? missing : stats::r_squared(m, p);
}

std::size_t fold_count(const Dataset& data, const FitContext& context) {
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < data.rows.size(); ++r)
    if (takes_part(data, r, context)) rows.push_back(r);
  return make_folds(data, rows, context).size();
}

FoldRun run_folds(const ModelFactory& make, const Dataset& data, const FitContext& context, bool applicable,
                  const std::string& label) {
  FitContext c = context;
  // The shortcuts (one fit of all rows, neighbour tables) take a group for one GPU: refit every fold.
  if (c.by_architecture) c.exact_refits = true;
  if (!c.memo) c.memo = std::make_shared<FoldMemo>();
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < data.rows.size(); ++r)
    if (takes_part(data, r, c)) rows.push_back(r);
  c.cv_rows = std::make_shared<const std::vector<std::size_t>>(rows);
  c.outer_group = -1;
  const std::vector<Fold> folds = make_folds(data, rows, c);
  std::vector<FoldResult> results(folds.size());

  // Folds are independent: each result lands in its own slot (core/parallel.hpp).
  std::atomic<std::size_t> done{0};
  std::atomic<bool> shown{false};
  const auto start = Clock::now();
  const bool report_wide = progress::active();
  try {
    parallel::for_each_index(folds.size(), [&](std::size_t i) {
      results[i] = run_one(make, data, folds[i], c, applicable);
      const std::size_t finished = ++done;
      const std::string count = "fold " + std::to_string(finished) + "/" + std::to_string(folds.size());
      if (report_wide) {  // the job's line, with its own estimate
        progress::advance(count);
        return;
      }
      const double elapsed = ms_since(start) / 1000;
      if (elapsed > 1 && finished < folds.size())
        shown = true, log::progress(label + ": " + count + ", about " +
                                    progress::duration_text(elapsed / double(finished) * double(folds.size() - finished)) + " left");
    });
  } catch (...) {
    if (shown) log::progress_done();
    throw;
  }
  if (shown) log::progress_done();

  FoldRun run;
  for (auto& r : results) {
    run.predictions.insert(run.predictions.end(), r.predictions.begin(), r.predictions.end());
    run.folds.push_back(std::move(r.info));
  }
  return run;
}

FoldRun run_split(const ModelFactory& make, const Dataset& data, const std::vector<std::size_t>& train,
                  const std::vector<std::size_t>& test, const FitContext& context, const std::string& label) {
  FitContext c = context;
  c.memo.reset();  // no fit of all rows to answer inner folds from: the test rows are not among them
  c.cv_rows.reset();
  c.outer_group = -1;
  const FoldResult r = run_one(make, data, Fold{-1, train, test}, c, make()->handles(c.selection), label);
  return {r.predictions, {r.info}};
}

}  // namespace volperf::model
