// Frame-time models and the §4.3 fixes on constructed sequences: positivity, the floor, term selection,
// and an error correction that acts on small changes only.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/QR>

#include "core/stats.hpp"
#include "frame/evaluate.hpp"
#include "model/nnls.hpp"
#include "frame/sequence.hpp"
#include "scene/bricks.hpp"
#include "volume/generate.hpp"

using namespace volperf;
using namespace volperf::frame;

namespace {

// Frames whose time is 0.4 ms + 3 ms per million estimated samples (times a little noise): the shape the
// kernel's cost has, with the thesis's features loosely related to it.
std::vector<FrameRecord> synthetic(int n, unsigned seed, double noise = 0.03) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> e(0, noise);
  std::vector<FrameRecord> out;
  for (int i = 0; i < n; ++i) {
    FrameRecord f;
    f.seq = i;
    f.features[RotX] = 360 * u(rng);
    f.features[RotY] = 360 * u(rng);
    f.features[Footprint] = 0.05 + 0.6 * u(rng);
    f.features[Depth] = 0.3 + 0.3 * u(rng);
    f.features[Alpha] = 0.02 + 0.5 * u(rng);
    f.features[Thickness] = 0.2 * u(rng);
    f.features[Megapixels] = 0.25;
    f.features[Distance] = 2 + u(rng);
    f.features[VisibleFraction] = u(rng);
    f.features[EstSamples] = f.features[Footprint] * (0.2 + 4 * u(rng));
    f.features[EstSamplesErt] = f.features[EstSamples] * (1 - 0.8 * f.features[Alpha]);
    f.features[EstBrickSteps] = 0.01 + 0.02 * u(rng);
    f.ms = f.median_ms = f.min_ms = (0.4 + 3 * f.features[EstSamplesErt]) * std::exp(e(rng));
    f.kernel_ms = {f.ms};
    out.push_back(f);
  }
  return out;
}

}  // namespace

TEST_CASE("frame model: the log-time model and the floor never predict negative or sub-floor times", "[frame]") {
  const auto train = synthetic(70, 1);
  double fastest = INFINITY;
  for (const auto& f : train) fastest = std::min(fastest, f.ms);
  const ModelSpec spec{"volperf", Form::Log, {{Footprint}, {Alpha}, {Depth}, {RotX}, {RotY}}, true};
  const FramePredictor m = FramePredictor::fit(spec, train);
  const FramePredictor thesis = FramePredictor::fit(thesis_spec(), train);
  CHECK(m.floor_ms() == Approx(floor_fraction * fastest));
  // Extreme and empty views, far outside the training ranges.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-3, 3);
  int thesis_negative = 0;
  for (int i = 0; i < 2000; ++i) {
    FeatureVector f{};
    for (double& x : f) x = std::max(0.0, u(rng));
    f[RotX] = 360 * std::abs(u(rng));
    f[RotY] = 360 * std::abs(u(rng));
    const double p = m.predict_ms(f);
    REQUIRE(std::isfinite(p));
    REQUIRE(p >= m.floor_ms());
    REQUIRE(m.base_ms(f) > 0);  // the log form is positive before the floor, too
    thesis_negative += thesis.predict_ms(f) < 0;
  }
  CHECK(thesis_negative > 0);  // what §4.1.2 saw: the plain linear model can go below zero
  // A linear-form model with the floor is clamped there.
  ModelSpec linear = spec;
  linear.form = Form::Linear;
  const FramePredictor l = FramePredictor::fit(linear, train);
  FeatureVector empty{};
  CHECK(l.predict_ms(empty) >= l.floor_ms());
}

TEST_CASE("frame model: cross-validated selection finds the term the times depend on", "[frame]") {
  const auto train = synthetic(70, 2), test = synthetic(70, 3);
  const Selection s = select_terms({"volperf", Form::Log, {}, true}, candidate_terms(), train);
  REQUIRE(!s.path.empty());
  CHECK(feature_names()[std::size_t(s.spec.terms.front().feature)] == "est_samples_ert");
  for (std::size_t i = 1; i < s.path.size(); ++i) CHECK(s.path[i].loo_r2 > s.path[i - 1].loo_r2);
  const FramePredictor m = FramePredictor::fit(s.spec, train);
  const auto p = predict_sequence(m, FeatureRanges::from(train), {.window = 0}, test);
  const Scores sc = score(test, predicted_ms(p));
  CHECK(sc.r2 > 0.9);
  CHECK(sc.negative == 0);
  // The thesis's five features know the samples only through footprint and alpha.
  const FramePredictor t = FramePredictor::fit(thesis_spec(), train);
  const Scores st = score(test, predicted_ms(predict_sequence(t, FeatureRanges::from(train), {.window = 0}, test)));
  CHECK(st.r2 < sc.r2);
  // Amounts of work enter the log form as power laws only: exp(c x samples) would explode beyond training.
  const std::vector<Term> log_candidates = candidate_terms(Form::Log);
  for (const Term& c : log_candidates)
    if (c.feature >= EstSamples || c.feature == Megapixels) CHECK(c.log);
  CHECK(std::count(log_candidates.begin(), log_candidates.end(), Term{Footprint, false}) == 1);
}

TEST_CASE("frame model: R^2 and relative error are computed on the values given", "[frame]") {
  CHECK(stats::r_squared({1, 2, 3}, {1, 2, 3}) == 1.0);
  CHECK(stats::r_squared({1, 2, 3}, {2, 2, 2}) == Approx(0.0));
  CHECK(stats::r_squared({1, 2, 3}, {3, 2, 1}) == Approx(-3.0));
  CHECK(median_relative_error({1, 2, 4}, {1.1, 2, 2}) == Approx(0.1));
  CHECK(std::isnan(stats::r_squared({2, 2}, {1, 3})));
  CHECK(std::isnan(stats::r_squared({}, {})));
}

TEST_CASE("frame correction: applies to small changes only, from the last frames' residuals", "[frame]") {
  FeatureRanges ranges;
  for (double& r : ranges.range) r = 1.0;
  ranges.range[RotX] = ranges.range[RotY] = 360;
  ranges.range[Megapixels] = 0;  // constant in training: any change of it is big
  ErrorCorrector c(ranges, {.window = 3, .small_change = 0.1}, 0.5);
  FeatureVector f{};
  f[Footprint] = 0.4;
  f[Alpha] = 0.2;
  f[Megapixels] = 0.25;
  // The model is 20 % low throughout: measured = 1.25 x model.
  const double model = 10, measured = 12.5;
  Corrected first = c.correct(f, model);
  CHECK_FALSE(first.applied);  // nothing observed yet
  CHECK(first.predicted_ms == model);
  c.observe(f, model, measured);
  for (int i = 1; i <= 4; ++i) {
    f[RotY] += 3;          // small camera steps: 3 degrees of 360
    f[Footprint] += 0.01;  // 1 % of the range
    const Corrected k = c.correct(f, model);
    CHECK(k.small_change);
    CHECK(k.applied);
    CHECK(k.predicted_ms == Approx(measured));
    c.observe(f, model, measured);
  }
  CHECK(c.window_size() == 3);
  // A transfer-function switch: alpha moves by 30 % of its range. No correction, and the window restarts.
  f[Alpha] = 0.5;
  const Corrected jump = c.correct(f, model);
  CHECK_FALSE(jump.small_change);
  CHECK_FALSE(jump.applied);
  CHECK(jump.predicted_ms == model);
  c.observe(f, model, 8.0);  // after the switch the model is 25 % high
  CHECK(c.window_size() == 1);
  f[RotY] += 2;
  const Corrected after = c.correct(f, model);
  CHECK(after.applied);
  CHECK(after.predicted_ms == Approx(8.0));  // only the residual of the new run counts
  // Rotations compare on the circle: 359 -> 1 degree is a 2 degree step.
  FeatureVector a{}, b{};
  a[RotY] = 359;
  b[RotY] = 1;
  CHECK(feature_change(a, b, ranges) == Approx(2.0 / 360));
  b[Megapixels] = 1;
  CHECK(std::isinf(feature_change(a, b, ranges)));
  // The floor holds under correction too.
  ErrorCorrector low(ranges, {.window = 2, .small_change = 0.1}, 5.0);
  low.observe(a, 6, 0.01);
  CHECK(low.correct(a, 6).predicted_ms == 5.0);
}

TEST_CASE("frame correction: a change is judged on the model's own features, the camera and alpha only", "[frame]") {
  FeatureRanges all;
  for (double& r : all.range) r = 1.0;
  all.range[RotX] = all.range[RotY] = 360;
  const FeatureRanges ranges = all.watching({EstSamplesErt});
  FeatureVector a{}, b{};
  b[Footprint] = 0.5;  // half the training range, but the model does not use it
  b[Thickness] = 0.3;
  CHECK(feature_change(a, b, ranges) == 0.0);
  CHECK(feature_change(a, b, all) == Approx(0.5));
  b[EstSamplesErt] = 0.05;
  CHECK(feature_change(a, b, ranges) == Approx(0.05));
  b[Alpha] = 0.4;  // a transfer-function switch ends the run whatever the model uses
  CHECK(feature_change(a, b, ranges) == Approx(0.4));
  FeatureVector c{};
  c[RotY] = 90;  // so does a camera jump, with the model's inputs unchanged
  CHECK(feature_change(a, c, ranges) == Approx(0.25));
  c = {};
  c[Distance] = 0.3;
  CHECK(feature_change(a, c, ranges) == Approx(0.3));
  // Through predict_sequence: a model on est_samples_ert alone keeps correcting while footprint jumps.
  std::vector<FrameRecord> train;
  for (int i = 0; i < 12; ++i) {
    FrameRecord f;
    f.features[EstSamplesErt] = 1 + i;
    f.features[Footprint] = 0.1 * (i % 2);
    f.ms = 2 + 3 * f.features[EstSamplesErt];
    train.push_back(f);
  }
  ModelSpec spec;
  spec.form = Form::NonNegative;
  spec.terms = {parse_term("est_samples_ert")};
  const FramePredictor model = FramePredictor::fit(spec, train);
  std::vector<FrameRecord> test;
  for (int i = 0; i < 6; ++i) {
    FrameRecord f;
    f.features[EstSamplesErt] = 5 + 0.01 * i;             // small steps of the model's feature
    f.features[Footprint] = i % 2 == 0 ? 0.0 : 0.1;       // the whole training range, every frame
    f.ms = 1.2 * (2 + 3 * f.features[EstSamplesErt]);     // the model is 20 % low
    test.push_back(f);
  }
  const auto p = predict_sequence(model, FeatureRanges::from(train), {.window = 3, .small_change = 0.1}, test);
  CHECK_FALSE(p[0].correction.applied);
  for (std::size_t i = 1; i < p.size(); ++i) {
    CHECK(p[i].correction.applied);
    CHECK(p[i].predicted_ms == Approx(test[i].ms).epsilon(0.01));
  }
}

TEST_CASE("frame correction: on a realistic sequence it acts within runs of small changes, never on a big one", "[frame]") {
  // Real features from the pre-pass over a generated volume, a constructed time.
  const auto vol = volume::generate("phantom", {48, 48, 48}, 4);
  const scene::BrickGrid grid = scene::build_brick_grid(vol, 16);
  FeatureProbe probe(vol, grid, 24);
  scene::RenderConfig base;
  base.width = base.height = 64;
  const auto configs = make_sequence(base, {.kind = SequenceKind::Realistic, .frames = 144, .seed = 4});
  const auto train_configs = make_sequence(base, {.kind = SequenceKind::Random, .frames = 70, .seed = 3});
  auto frames_of = [&](const std::vector<scene::RenderConfig>& cs) {
    std::vector<FrameRecord> out;
    for (const auto& c : cs) {
      FrameRecord f;
      f.config = c;
      f.features = probe.compute(c, scene::brick_visibility(grid, c)).features;
      f.ms = 1 + 4 * f.features[EstSamplesErt];
      out.push_back(f);
    }
    return out;
  };
  const auto frames = frames_of(configs);
  const FeatureRanges ranges = FeatureRanges::from(frames_of(train_configs));
  const CorrectionOptions options{.window = 3, .small_change = 0.1};
  ErrorCorrector c(ranges, options, 0.5);
  int applied = 0, switches = 0, big = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Corrected k = c.correct(frames[i].features, 0.8 * frames[i].ms);  // a model 20 % low
    if (k.applied) {
      ++applied;
      CHECK(k.change <= options.small_change);
      CHECK(k.predicted_ms == Approx(frames[i].ms).epsilon(0.02));  // the residuals of its run fix it
    }
    if (!k.small_change) {
      ++big;
      CHECK_FALSE(k.applied);
    }
    switches += i > 0 && !(frames[i].config.tf == frames[i - 1].config.tf);
    c.observe(frames[i].features, 0.8 * frames[i].ms, frames[i].ms);
  }
  CHECK(switches >= 4);
  CHECK(big >= 3);    // transfer-function switches that move the features
  CHECK(big <= switches + 1);  // camera steps of a few degrees never count as big
  CHECK(applied >= int(frames.size()) - 2 * big - 1);
}

TEST_CASE("frame nnls: the active-set solution is the best non-negative subset fit and meets the KKT conditions", "[frame]") {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 30, k = 4;
    Eigen::MatrixXd a(n, k);
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < k; ++j) a(i, j) = std::abs(g(rng)) * (j + 1);
      y[i] = 2 * a(i, 0) - 1.5 * a(i, 1) + 0.3 * a(i, 3) + 0.5 * g(rng);
    }
    const std::vector<std::string> names = {"a", "b", "c", "d"};
    const model::NnlsFit fit = model::fit_nnls(a, y, names);
    REQUIRE((fit.coefficients.array() >= 0).all());
    CHECK(fit.converged);
    // Brute force: the best least-squares fit over every column subset whose coefficients are all positive.
    double best = (y).squaredNorm();
    Eigen::VectorXd best_x = Eigen::VectorXd::Zero(k);
    for (int mask = 1; mask < (1 << k); ++mask) {
      std::vector<int> cols;
      for (int j = 0; j < k; ++j)
        if (mask & (1 << j)) cols.push_back(j);
      Eigen::MatrixXd sub(n, Eigen::Index(cols.size()));
      for (std::size_t c = 0; c < cols.size(); ++c) sub.col(Eigen::Index(c)) = a.col(cols[c]);
      const Eigen::VectorXd s = sub.colPivHouseholderQr().solve(y);
      if ((s.array() <= 0).any()) continue;
      const double rss = (y - sub * s).squaredNorm();
      if (rss < best) {
        best = rss;
        best_x.setZero();
        for (std::size_t c = 0; c < cols.size(); ++c) best_x[cols[c]] = s[Eigen::Index(c)];
      }
    }
    CHECK((fit.coefficients - best_x).norm() < 1e-8 * (1 + best_x.norm()));
    const Eigen::VectorXd w = a.transpose() * (y - a * fit.coefficients);
    for (int j = 0; j < k; ++j) {
      if (fit.coefficients[j] > 0)
        CHECK(std::abs(w[j]) < 1e-8 * a.col(j).norm() * (1 + y.norm()));
      else
        CHECK(w[j] <= 1e-8 * a.col(j).norm() * (1 + y.norm()));
    }
    CHECK(fit.coefficients[1] == 0);  // the negative true coefficient is held at the bound
  }
}
