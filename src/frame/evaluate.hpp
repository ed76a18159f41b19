#pragma once
// Evaluation of frame-time models the way they would be used: frame by frame, each prediction made from
// the features before the frame is rendered, the error correction fed with the measured times of the
// frames before it.
#include <string>
#include <vector>

#include "frame/correction.hpp"
#include "frame/model.hpp"

namespace volperf::frame {

struct FramePrediction {
  double model_ms = 0;      // the fitted model alone
  double predicted_ms = 0;  // with floor and correction
  Corrected correction;
  double predict_us = 0;    // wall time of model + correction for this frame
};

struct Scores {
  double r2 = 0;                 // on milliseconds
  double median_rel_error = 0;
  double max_rel_error = 0;
  int negative = 0;              // predictions below zero
  int floored = 0;               // predictions raised to the floor
};

// The correction judges a change on the model's own features, the camera and alpha (FeatureRanges::watching).
std::vector<FramePrediction> predict_sequence(const FramePredictor& model, const FeatureRanges& ranges,
                                              const CorrectionOptions& correction, const std::vector<FrameRecord>& frames);
Scores score(const std::vector<FrameRecord>& frames, const std::vector<double>& predicted, double floor_ms = 0);
std::vector<double> predicted_ms(const std::vector<FramePrediction>& p);
std::vector<double> model_ms(const std::vector<FramePrediction>& p);  // without correction (floor kept)

// One line of the ablation table (thesis Tables 4.2-4.4).
struct AblationRow {
  std::string group;  // "thesis", "volperf", "training size"
  std::string model;  // what was fitted
  std::string terms;
  int train_frames = 0;
  double train_r2 = 0, test_r2 = 0, test_median_rel_error = 0;
  int test_negative = 0;
};

// Thesis model with every feature, without alpha, without each feature, without depth and footprint,
// without rotation; volperf's model without each of its terms, the `alternatives` (other forms' choices),
// the log form on the thesis's five features, the unconstrained linear form on volperf's terms; thesis
// and volperf at 30/50/70/140 training frames (the terms stay those chosen on all training frames).
std::vector<AblationRow> ablation(const ModelSpec& volperf, const std::vector<ModelSpec>& alternatives,
                                  const std::vector<FrameRecord>& train,
                                  const std::vector<FrameRecord>& test, const CorrectionOptions& correction);

}  // namespace volperf::frame
