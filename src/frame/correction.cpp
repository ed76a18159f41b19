#include "frame/correction.hpp"

#include <algorithm>
#include <cmath>

namespace volperf::frame {

FeatureRanges FeatureRanges::from(const std::vector<FrameRecord>& train) {
  FeatureRanges r;
  for (int f = 0; f < feature_count; ++f) {
    if (f == RotX || f == RotY) {
      r.range[f] = 360;
      continue;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& t : train) {
      lo = std::min(lo, t.features[f]);
      hi = std::max(hi, t.features[f]);
    }
    r.range[f] = train.empty() ? 0 : hi - lo;
  }
  return r;
}

FeatureRanges FeatureRanges::watching(const std::vector<int>& features) const {
  FeatureRanges r = *this;
  r.watched.fill(false);
  r.watched[Alpha] = r.watched[RotX] = r.watched[RotY] = r.watched[Distance] = true;
  for (int f : features) r.watched.at(f) = true;
  return r;
}

double feature_change(const FeatureVector& a, const FeatureVector& b, const FeatureRanges& ranges) {
  double worst = 0;
  for (int f = 0; f < feature_count; ++f) {
    if (!ranges.watched[f]) continue;
    double d = std::abs(b[f] - a[f]);
    if (f == RotX || f == RotY) d = std::min(std::fmod(d, 360.0), 360.0 - std::fmod(d, 360.0));
    if (d == 0) continue;
    if (!(ranges.range[f] > 0)) return INFINITY;
    worst = std::max(worst, d / ranges.range[f]);
  }
  return worst;
}

Corrected ErrorCorrector::correct(const FeatureVector& next, double model_ms) const {
  Corrected c;
  c.change = last_ ? feature_change(*last_, next, ranges_) : INFINITY;
  c.small_change = c.change <= options_.small_change;
  const double base = std::max(floor_ms_, model_ms);
  c.applied = c.small_change && options_.window > 0 && !residuals_.empty() && base > 0;
  if (c.applied) {
    double mean = 0;
    for (double r : residuals_) mean += r;
    c.factor = std::exp(mean / double(residuals_.size()));
  }
  c.predicted_ms = std::max(floor_ms_, base * c.factor);
  return c;
}

void ErrorCorrector::observe(const FeatureVector& features, double model_ms, double measured_ms) {
  const bool small = last_ && feature_change(*last_, features, ranges_) <= options_.small_change;
  if (!small) residuals_.clear();  // a new run of small changes starts here
  last_ = features;
  // The residual against the floored model prediction: that is what the correction multiplies.
  const double base = std::max(floor_ms_, model_ms);
  if (options_.window > 0 && base > 0 && measured_ms > 0) {
    residuals_.push_back(std::log(measured_ms / base));
    while (int(residuals_.size()) > options_.window) residuals_.pop_front();
  }
}

}  // namespace volperf::frame
