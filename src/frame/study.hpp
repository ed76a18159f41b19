#pragma once
// The whole experiment of thesis §4.1 on the current device: measure a random training sequence and an
// independent test sequence (random or realistic), choose volperf's terms by cross-validation on the
// training frames, fit it and the thesis's baseline, predict the test frames online, and ablate.
#include <functional>
#include <string>
#include <vector>

#include "frame/evaluate.hpp"
#include "frame/sequence.hpp"

namespace volperf::frame {

struct StudyOptions {
  SequenceKind test_kind = SequenceKind::Random;
  // Twice the thesis's 70: forward selection among ~35 candidates is noisy on 70 frames. Refitting 48 stored
  // runs of the 8 shared volumes (3 seeds) on all 140 training frames instead of their first 70 raised the
  // random test sequences' R^2 by 0.006 on average (16 up, 7 down) and their lowest from 0.907 to 0.926, on
  // the same test frames (docs/measurements.md, "More training frames, a finer probe").
  int train_frames = 140;
  int test_frames = 70;
  std::uint64_t seed = 1;  // training sequence; the test sequence uses seed + 1
  scene::RenderConfig base;  // image size, step, mode; camera and transfer function come from the sequences
  int probe_resolution = default_probe_resolution;
  MeasureOptions measure;
  CorrectionOptions correction;
  std::vector<Term> terms;  // empty: chosen by cross-validation
  // Forms tried (the better leave-one-out R^2 wins); with `terms` the first is used.
  std::vector<Form> forms = {Form::NonNegative, Form::Log};
  std::function<void(const std::string& what, int done, int total)> progress;
};

struct StudyResult {
  std::vector<FrameRecord> train, test;
  Selection selection;
  std::vector<Selection> form_selections;  // each form's choice, in StudyOptions::forms order
  FramePredictor model, thesis;
  std::vector<FramePrediction> train_predictions, test_predictions, thesis_test;
  Scores train_scores, test_scores, test_uncorrected, thesis_train, thesis_test_scores;
  std::vector<AblationRow> ablation;
  double median_frame_ms = 0;  // over all measured frames
  double feature_us = 0;       // median per-frame pre-pass
  double predict_us = 0;       // median model + correction
  double tf_us = 0;            // median per-brick opacity update, over the frames that changed the function
  double timing_spread = 0;    // median over frames of MAD / median of their repeats (timing noise)
  double value_lo = 0, value_hi = 1;  // the range random transfer functions were placed in
};

// Values 0..1 the volume holds above the noise threshold: its 2nd and 99.5th percentiles there.
std::pair<double, double> value_range(const volume::Volume& volume, double noise_threshold = 0.05);

// Measures both sequences (the expensive part), then fits and evaluates (`analyse`).
StudyResult run_study(render::Renderer& renderer, const StudyOptions& options);
// Everything after the measurements, on frames measured now or loaded from the database.
void analyse(StudyResult& result, const StudyOptions& options);

}  // namespace volperf::frame
