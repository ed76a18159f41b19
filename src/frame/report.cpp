#include "frame/report.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/json_number.hpp"
#include "core/output.hpp"

namespace volperf::frame {

using nlohmann::json;

namespace {

json scores_json(const Scores& s) {
  return {{"r2", json_number(s.r2)}, {"median_rel_error", json_number(s.median_rel_error)},
          {"max_rel_error", json_number(s.max_rel_error)}, {"negative_predictions", s.negative}, {"floored", s.floored}};
}

json features_json(const FeatureVector& f) {
  json j = json::object();
  for (int k = 0; k < feature_count; ++k) j[feature_names()[std::size_t(k)]] = f[std::size_t(k)];
  return j;
}

}  // namespace

json model_json(const FramePredictor& m) {
  const auto& fit = m.fit_result();
  json terms = json::array();
  for (std::size_t j = 0; j < m.spec().terms.size(); ++j) {
    const Eigen::Index k = Eigen::Index(j) + 1;
    terms.push_back({{"term", m.spec().terms[j].name()}, {"offset", m.spec().terms[j].offset},
                     {"coefficient", json_number(fit.coefficients[k])}, {"std_error", json_number(fit.std_errors[k])}});
  }
  return {{"name", m.spec().name},
          {"form", to_string(m.spec().form)},
          {"target", m.spec().form == Form::Log ? "log(ms)" : "ms"},
          {"coefficients_nonnegative", m.spec().form == Form::NonNegative},
          {"intercept", json_number(fit.coefficients[0])},
          {"terms", terms},
          {"floor_ms", m.spec().floor ? json_number(m.floor_ms()) : json()},
          {"train_r2", json_number(m.train_r2())},
          {"rank", fit.rank},
          {"condition_number", json_number(fit.condition_number)},
          {"warnings", fit.warnings}};
}

json study_json(const StudyResult& r) {
  json frames = json::array();
  auto add = [&](const std::string& role, const std::vector<FrameRecord>& seq, const std::vector<FramePrediction>& pred,
                 const std::vector<FramePrediction>* thesis) {
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const FrameRecord& f = seq[i];
      const FramePrediction& p = pred[i];
      json j = {{"role", role},
                {"seq", f.seq},
                {"measured_ms", f.ms},
                {"median_ms", f.median_ms},
                {"min_ms", f.min_ms},
                {"mad_ms", f.mad_ms},
                {"predicted_ms", json_number(p.predicted_ms)},
                {"model_ms", json_number(p.model_ms)},
                {"corrected", p.correction.applied},
                {"correction_factor", p.correction.factor},
                {"feature_change", json_number(p.correction.change)},
                {"thesis_ms", json_number(thesis ? (*thesis)[i].predicted_ms : r.thesis.predict_ms(f.features))},
                {"features", features_json(f.features)},
                {"feature_us", f.feature_us},
                {"tf_us", f.tf_us},
                {"predict_us", p.predict_us},
                {"probe_rays", f.work.rays},
                {"probe_brick_steps", f.work.brick_steps},
                {"tf", f.config.tf.name()}};
      if (f.counted)
        j["counted"] = {{"samples", f.counted->samples}, {"rays", f.counted->rays},
                        {"rays_terminated_early", f.counted->rays_terminated_early},
                        {"bricks_visited", f.counted->bricks_visited}, {"bricks_skipped", f.counted->bricks_skipped}};
      for (int k = 0; k < feature_count; ++k) j[feature_names()[std::size_t(k)]] = f.features[std::size_t(k)];
      frames.push_back(j);
    }
  };
  add("train", r.train, r.train_predictions, nullptr);
  add("test", r.test, r.test_predictions, &r.thesis_test);

  auto path = [](const Selection& sel) {
    json steps = json::array();
    for (const auto& s : sel.path) steps.push_back({{"added", s.term}, {"loo_r2", json_number(s.loo_r2)}});
    return steps;
  };
  json selection = path(r.selection);
  json forms = json::array();
  for (const auto& sel : r.form_selections)
    forms.push_back({{"form", to_string(sel.spec.form)}, {"loo_r2", sel.path.empty() ? json() : json_number(sel.path.back().loo_r2)},
                     {"path", path(sel)}});
  json ablation = json::array();
  for (const auto& a : r.ablation)
    ablation.push_back({{"group", a.group}, {"model", a.model}, {"terms", a.terms}, {"train_frames", a.train_frames},
                        {"train_r2", json_number(a.train_r2)}, {"test_r2", json_number(a.test_r2)},
                        {"test_median_rel_error", json_number(a.test_median_rel_error)}, {"test_negative", a.test_negative}});
  const double cost_us = r.feature_us + r.predict_us;
  return {{"r2_on", "milliseconds"},
          {"train_r2", json_number(r.train_scores.r2)},
          {"test_r2", json_number(r.test_scores.r2)},
          {"test_median_rel_error", json_number(r.test_scores.median_rel_error)},
          {"train_median_rel_error", json_number(r.train_scores.median_rel_error)},
          {"test_r2_uncorrected", json_number(r.test_uncorrected.r2)},
          {"test_median_rel_error_uncorrected", json_number(r.test_uncorrected.median_rel_error)},
          {"predict_us", r.predict_us},
          {"feature_us", r.feature_us},
          {"tf_change_us", r.tf_us},
          {"median_frame_ms", r.median_frame_ms},
          {"timing_spread", r.timing_spread},
          {"prediction_cost_fraction", r.median_frame_ms > 0 ? cost_us / (r.median_frame_ms * 1e3) : 0.0},
          {"corrected_frames", [&] {
             int n = 0;
             for (const auto& p : r.test_predictions) n += p.correction.applied;
             return n;
           }()},
          {"train", scores_json(r.train_scores)},
          {"test", scores_json(r.test_scores)},
          {"test_uncorrected", scores_json(r.test_uncorrected)},
          {"model", model_json(r.model)},
          {"thesis", {{"model", model_json(r.thesis)}, {"train", scores_json(r.thesis_train)},
                      {"test", scores_json(r.thesis_test_scores)}}},
          {"selection", selection},
          {"form_selection", forms},
          {"ablation", ablation},
          {"value_range", {r.value_lo, r.value_hi}},
          {"frames", frames}};
}

void write_csv(const StudyResult& r, const std::string& path) {
  std::ostringstream out;
  std::vector<std::string> header = {"role", "seq", "measured_ms", "mad_ms", "min_ms", "predicted_ms", "model_ms", "thesis_ms",
                                     "corrected", "correction_factor", "feature_change", "rotate_x", "rotate_y", "distance", "tf"};
  for (const auto& n : feature_names()) header.push_back(n);
  for (const char* n : {"feature_us", "tf_us", "predict_us", "probe_rays", "probe_brick_steps", "counted_samples",
                        "counted_rays", "counted_bricks_visited", "counted_packet_samples", "counted_samples_busiest"})
    header.push_back(n);
  out << csv::line(header);
  auto fmt = [](double v) {
    if (!std::isfinite(v)) return std::string();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  auto rows = [&](const std::string& role, const std::vector<FrameRecord>& seq, const std::vector<FramePrediction>& pred,
                  const std::vector<FramePrediction>* thesis) {
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const FrameRecord& f = seq[i];
      const FramePrediction& p = pred[i];
      std::vector<std::string> row = {role, std::to_string(f.seq), fmt(f.ms), fmt(f.mad_ms), fmt(f.min_ms), fmt(p.predicted_ms),
                                      fmt(p.model_ms), fmt(thesis ? (*thesis)[i].predicted_ms : r.thesis.predict_ms(f.features)),
                                      p.correction.applied ? "1" : "0", fmt(p.correction.factor), fmt(p.correction.change),
                                      fmt(f.config.rotate_x_deg), fmt(f.config.rotate_y_deg), fmt(f.config.distance),
                                      f.config.tf.name()};
      for (double v : f.features) row.push_back(fmt(v));
      for (double v : {f.feature_us, f.tf_us, p.predict_us, double(f.work.rays), double(f.work.brick_steps)}) row.push_back(fmt(v));
      for (double v : {f.counted ? double(f.counted->samples) : NAN, f.counted ? double(f.counted->rays) : NAN,
                       f.counted ? double(f.counted->bricks_visited) : NAN, f.counted_packet_samples,
                       f.counted_samples_busiest})
        row.push_back(fmt(v));
      out << csv::line(row);
    }
  };
  rows("train", r.train, r.train_predictions, nullptr);
  rows("test", r.test, r.test_predictions, &r.thesis_test);
  output::write_file(path, out.str());
}

}  // namespace volperf::frame
