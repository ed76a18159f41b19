#include "frame/evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/stats.hpp"
#include "core/util.hpp"

namespace volperf::frame {

std::vector<FramePrediction> predict_sequence(const FramePredictor& model, const FeatureRanges& ranges,
                                              const CorrectionOptions& correction, const std::vector<FrameRecord>& frames) {
  std::vector<int> used;
  for (const Term& t : model.spec().terms) used.push_back(t.feature);
  ErrorCorrector corrector(ranges.watching(used), correction, model.spec().floor ? model.floor_ms() : -INFINITY);
  std::vector<FramePrediction> out;
  for (const auto& f : frames) {
    FramePrediction p;
    const auto start = std::chrono::steady_clock::now();
    p.model_ms = model.base_ms(f.features);
    p.correction = corrector.correct(f.features, p.model_ms);
    p.predict_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    p.predicted_ms = p.correction.predicted_ms;
    corrector.observe(f.features, p.model_ms, f.ms);
    out.push_back(p);
  }
  return out;
}

Scores score(const std::vector<FrameRecord>& frames, const std::vector<double>& predicted, double floor_ms) {
  Scores s;
  std::vector<double> measured;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    measured.push_back(frames[i].ms);
    s.negative += predicted[i] < 0;
    s.floored += floor_ms > 0 && predicted[i] <= floor_ms;
    s.max_rel_error = std::max(s.max_rel_error, std::abs(predicted[i] - measured[i]) / measured[i]);
  }
  s.r2 = stats::r_squared(measured, predicted);
  s.median_rel_error = median_relative_error(measured, predicted);
  return s;
}

std::vector<double> predicted_ms(const std::vector<FramePrediction>& p) {
  std::vector<double> out;
  for (const auto& x : p) out.push_back(x.predicted_ms);
  return out;
}

std::vector<double> model_ms(const std::vector<FramePrediction>& p) {
  std::vector<double> out;
  for (const auto& x : p) out.push_back(x.model_ms);
  return out;
}

namespace {

std::string join_terms(const ModelSpec& s) {
  std::vector<std::string> names;
  for (const auto& t : s.terms) names.push_back(t.name());
  return names.empty() ? "(intercept only)" : util::join(names, " + ");
}

ModelSpec without(ModelSpec s, std::vector<int> features, const std::string& name) {
  std::erase_if(s.terms, [&](const Term& t) { return std::find(features.begin(), features.end(), t.feature) != features.end(); });
  s.name = name;
  return s;
}

}  // namespace

std::vector<AblationRow> ablation(const ModelSpec& volperf, const std::vector<ModelSpec>& alternatives,
                                  const std::vector<FrameRecord>& train,
                                  const std::vector<FrameRecord>& test, const CorrectionOptions& correction) {
  const FeatureRanges ranges = FeatureRanges::from(train);
  std::vector<AblationRow> rows;
  auto run = [&](const std::string& group, const ModelSpec& spec, std::size_t n) {
    const std::vector<FrameRecord> sub(train.begin(), train.begin() + std::ptrdiff_t(std::min(n, train.size())));
    AblationRow row{group, spec.name, join_terms(spec), int(sub.size())};
    try {
      const FramePredictor m = FramePredictor::fit(spec, sub);
      // The thesis's rows are its plain model; volperf's are the whole predictor (floor and correction).
      const CorrectionOptions c = spec.floor ? correction : CorrectionOptions{.window = 0};
      const auto p = predict_sequence(m, ranges, c, test);
      const Scores s = score(test, predicted_ms(p));
      row.train_r2 = m.train_r2();
      row.test_r2 = s.r2;
      row.test_median_rel_error = s.median_rel_error;
      row.test_negative = s.negative;
    } catch (const std::invalid_argument&) {
      row.train_r2 = row.test_r2 = row.test_median_rel_error = NAN;
    }
    rows.push_back(row);
  };
  const ModelSpec thesis = thesis_spec();
  run("thesis", thesis, train.size());
  run("thesis", without(thesis, {Alpha}, "without alpha (ERT attribute)"), train.size());
  run("thesis", without(thesis, {Depth}, "without depth"), train.size());
  run("thesis", without(thesis, {Footprint}, "without footprint"), train.size());
  run("thesis", without(thesis, {Depth, Footprint}, "without depth and footprint"), train.size());
  run("thesis", without(thesis, {RotX, RotY}, "without rotation"), train.size());
  run("volperf", volperf, train.size());
  for (const Term& t : volperf.terms) run("volperf", without(volperf, {t.feature}, "without " + t.name()), train.size());
  // Table 4.2's question for volperf: the samples estimate without its early-ray-termination part.
  ModelSpec no_ert = volperf;
  bool replaced = false;
  for (Term& t : no_ert.terms)
    if (t.feature == EstSamplesErt) {
      t.feature = EstSamples;
      replaced = true;
    }
  no_ert.name = "without the ERT estimate (est_samples for est_samples_ert)";
  if (replaced) run("volperf", no_ert, train.size());
  for (const ModelSpec& a : alternatives) run("volperf", a, train.size());
  ModelSpec volperf_thesis_terms = thesis;
  volperf_thesis_terms.name = "log form, floor, correction on the thesis's features";
  volperf_thesis_terms.form = Form::Log;
  volperf_thesis_terms.floor = true;
  run("volperf", volperf_thesis_terms, train.size());
  ModelSpec linear = volperf;
  linear.name = "unconstrained linear form (ms) on the same terms";
  linear.form = Form::Linear;
  run("volperf", linear, train.size());
  for (std::size_t n : {30, 50, 70, 140}) {
    if (n > train.size()) continue;
    run("training size", thesis, n);
    run("training size", volperf, n);
  }
  return rows;
}

}  // namespace volperf::frame
