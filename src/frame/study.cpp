#include "frame/study.hpp"

#include <cmath>

#include "core/stats.hpp"
#include "volume/stats.hpp"

namespace volperf::frame {

std::pair<double, double> value_range(const volume::Volume& v, double noise) {
  const volume::VolumeStats s = volume::compute_stats(v, noise);
  const auto& h = s.histogram;
  const std::size_t first = std::size_t(std::ceil(noise * double(h.size())));
  std::uint64_t total = 0;
  for (std::size_t b = first; b < h.size(); ++b) total += h[b];
  if (total == 0) return {noise, 1.0};
  auto quantile = [&](double q) {
    std::uint64_t seen = 0;
    for (std::size_t b = first; b < h.size(); ++b) {
      seen += h[b];
      if (double(seen) >= q * double(total)) return (double(b) + 0.5) / double(h.size());
    }
    return 1.0;
  };
  return {quantile(0.02), quantile(0.995)};
}

StudyResult run_study(render::Renderer& renderer, const StudyOptions& o) {
  StudyResult r;
  const volume::Volume& rendered = renderer.rendered_volume(o.base.downsample);
  std::tie(r.value_lo, r.value_hi) = value_range(rendered);
  FeatureProbe probe(rendered, renderer.brick_grid(o.base.downsample, o.base.brick_size), o.probe_resolution,
                     renderer.group_schedule(o.base));
  SequenceOptions train{.kind = SequenceKind::Random, .frames = o.train_frames, .seed = o.seed};
  train.value_lo = r.value_lo;
  train.value_hi = r.value_hi;
  SequenceOptions test = train;
  test.kind = o.test_kind;
  test.frames = o.test_frames;
  test.seed = o.seed + 1;
  MeasureOptions m = o.measure;
  if (o.progress) m.progress = [&](int done, int total) { o.progress("timing", done, total); };
  auto both = measure_sequences(renderer, probe, {make_sequence(o.base, train), make_sequence(o.base, test)}, m);
  r.train = std::move(both[0]);
  r.test = std::move(both[1]);
  analyse(r, o);
  return r;
}

void analyse(StudyResult& r, const StudyOptions& o) {
  if (o.terms.empty()) {
    // Each form picks its terms by leave-one-out R^2; the form with the better score is the model.
    r.selection = {};
    double best = -INFINITY;
    for (Form form : o.forms) {
      Selection s = select_terms({"volperf", form, {}, true}, candidate_blocks(form), r.train);
      const double score = s.path.empty() ? -INFINITY : s.path.back().loo_r2;
      r.form_selections.push_back(s);
      if (score > best) {
        best = score;
        r.selection = s;
      }
    }
  } else {
    r.selection.spec = {"volperf", o.forms.front(), o.terms, true};
    r.selection.path.push_back({"", loo_r2(r.selection.spec, r.train)});
  }
  r.model = FramePredictor::fit(r.selection.spec, r.train);
  r.thesis = FramePredictor::fit(thesis_spec(), r.train);
  const FeatureRanges ranges = FeatureRanges::from(r.train);
  // Training frames are predicted in-sample, without correction (the training sequence is all big jumps).
  r.train_predictions = predict_sequence(r.model, ranges, {.window = 0}, r.train);
  r.test_predictions = predict_sequence(r.model, ranges, o.correction, r.test);
  r.thesis_test = predict_sequence(r.thesis, ranges, {.window = 0}, r.test);
  r.train_scores = score(r.train, predicted_ms(r.train_predictions), r.model.floor_ms());
  r.test_scores = score(r.test, predicted_ms(r.test_predictions), r.model.floor_ms());
  std::vector<double> uncorrected;
  for (const auto& p : r.test_predictions) uncorrected.push_back(std::max(r.model.floor_ms(), p.model_ms));
  r.test_uncorrected = score(r.test, uncorrected, r.model.floor_ms());
  std::vector<double> thesis_train;
  for (const auto& f : r.train) thesis_train.push_back(r.thesis.predict_ms(f.features));
  r.thesis_train = score(r.train, thesis_train);
  r.thesis_test_scores = score(r.test, predicted_ms(r.thesis_test));
  std::vector<ModelSpec> others;
  for (const auto& s : r.form_selections)
    if (s.spec.form != r.selection.spec.form) {
      others.push_back(s.spec);
      others.back().name = to_string(s.spec.form) + " form, its own terms by CV";
    }
  r.ablation = ablation(r.selection.spec, others, r.train, r.test, o.correction);

  std::vector<double> ms, feature, predict, tf, spread;
  for (const auto* seq : {&r.train, &r.test})
    for (const auto& f : *seq) {
      ms.push_back(f.ms);
      if (f.median_ms > 0) spread.push_back(f.mad_ms / f.median_ms);
      feature.push_back(f.feature_us);
      if (f.tf_us > 0) tf.push_back(f.tf_us);
    }
  for (const auto& p : r.test_predictions) predict.push_back(p.predict_us);
  r.median_frame_ms = ms.empty() ? 0 : stats::median(ms);
  r.feature_us = feature.empty() ? 0 : stats::median(feature);
  r.predict_us = predict.empty() ? 0 : stats::median(predict);
  r.tf_us = tf.empty() ? 0 : stats::median(tf);
  r.timing_spread = spread.empty() ? 0 : stats::median(spread);
}

}  // namespace volperf::frame
