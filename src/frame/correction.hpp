#pragma once
// The error-correction term of §4.3: the model's recent residuals, applied only while the interaction
// changes little, so that the (mostly right) predictions after big changes are not distorted.
//
// Residuals are multiplicative, r = log(measured / predicted). A change from the last measured frame to the
// next one is *small* when every watched feature moves by at most `small_change` of the range it spans in
// the training sequence (rotations compared on the circle). The watched features are the model's own terms,
// the camera (rotations and distance) and the transfer function's mean alpha (FeatureRanges::watching): the
// model's error carries over while its inputs, the view and the transfer function change little (a
// transfer-function switch changes the per-sample cost mix; a camera jump with similar model inputs still
// changes the unmodelled view-dependent cost). Watching every feature let the probe-quantised geometry
// (footprint and thickness from 16 x 16 rays, which jump by several probe rays on a small camera step) end
// runs the model's error carried over (docs/measurements.md, "Dynamic frame prediction"). Small changes extend the current run of frames;
// a big change (a transfer-function switch, a jump of the camera) ends it: the window is cleared and the
// next frame gets no correction. Within a run the correction is the mean residual of the last `window`
// frames: predicted = max(floor, model x exp(mean r)).
#include <deque>
#include <optional>

#include "frame/features.hpp"
#include "frame/measure.hpp"

namespace volperf::frame {

struct CorrectionOptions {
  int window = 3;             // residuals averaged (0 switches the correction off)
  double small_change = 0.1;  // largest feature change, as a fraction of its training range
};

struct FeatureRanges {
  FeatureVector range{};  // max - min over the training frames (rotations: 360)
  std::array<bool, feature_count> watched = [] {  // the features feature_change compares (default: all)
    std::array<bool, feature_count> all;
    all.fill(true);
    return all;
  }();
  static FeatureRanges from(const std::vector<FrameRecord>& train);
  // The same ranges, watching only the given features, the camera (RotX, RotY, Distance) and Alpha.
  FeatureRanges watching(const std::vector<int>& features) const;
};

// Largest |change| / range over the watched features (0 for one that is constant in training and here).
// A watched feature that changes but was constant in training counts as a big change (infinity).
double feature_change(const FeatureVector& from, const FeatureVector& to, const FeatureRanges& ranges);

struct Corrected {
  double predicted_ms = 0;
  double factor = 1;         // applied multiplier (1 when not applied)
  bool small_change = false;  // the change from the last observed frame was small
  bool applied = false;       // small and with residuals in the window
  double change = 0;          // feature_change from the last observed frame (infinity before the first)
};

class ErrorCorrector {
 public:
  ErrorCorrector(FeatureRanges ranges, CorrectionOptions options, double floor_ms)
      : ranges_(ranges), options_(options), floor_ms_(floor_ms) {}

  // The prediction for the next frame from the model's prediction `model_ms` (before the floor).
  Corrected correct(const FeatureVector& next, double model_ms) const;
  // After the frame: its features, the model's prediction and the measured time.
  void observe(const FeatureVector& features, double model_ms, double measured_ms);
  std::size_t window_size() const { return residuals_.size(); }

 private:
  FeatureRanges ranges_;
  CorrectionOptions options_;
  double floor_ms_;
  std::optional<FeatureVector> last_;
  std::deque<double> residuals_;
};

}  // namespace volperf::frame
