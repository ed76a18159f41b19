#pragma once
// Frame-time models on the per-frame features, fitted with the project's OLS (src/model/ols.hpp).
//
// The thesis's model (§3.2.2) is plain OLS of the time on rotation x/y, depth, footprint and alpha; it can
// predict negative times (§4.1.2, Fig. 4.4). volperf's model cannot: it is either a non-negative
// combination of non-negative work measures (NNLS: the kernel's time is launch + per-sample + per-brick
// costs, none of them negative) or a log-time model (exp(...) > 0), whichever cross-validates better on
// the training frames, with terms chosen by cross-validation; then a floor derived from the training
// sequence (§4.3) keeps every prediction at or above half the fastest training frame.
#include <string>
#include <vector>

#include "frame/measure.hpp"
#include "model/ols.hpp"

namespace volperf::frame {

// A column of the design: a feature, or log(feature + offset) with the offset fixed at fit time.
struct Term {
  int feature = 0;
  bool log = false;
  double offset = 0;  // log terms: 1 % of the feature's largest training value, so zeros stay finite
  std::string name() const;  // "footprint", "log(est_samples_ert)"
  double value(const FeatureVector& f) const;
  bool operator==(const Term& o) const { return feature == o.feature && log == o.log; }
};
Term parse_term(const std::string& text);  // "name" or "log(name)"; throws std::invalid_argument

// Target and constraint: milliseconds (OLS, may go negative), log milliseconds (OLS, exp(...) > 0), or
// milliseconds with every coefficient including the intercept >= 0 on non-negative terms (NNLS, >= 0).
enum class Form { Linear, Log, NonNegative };
std::string to_string(Form form);  // linear, log, nonnegative
Form parse_form(const std::string& text);  // throws std::invalid_argument

struct ModelSpec {
  std::string name;
  Form form = Form::Log;
  std::vector<Term> terms;
  bool floor = true;  // clamp predictions at the training floor
};

// Half the fastest training frame: kernel launch and ray set-up never vanish, and a view emptier than any
// training view may still be somewhat faster than all of them.
inline constexpr double floor_fraction = 0.5;

class FramePredictor {
 public:
  // Throws std::invalid_argument when the training frames cannot identify the model (too few rows).
  static FramePredictor fit(const ModelSpec& spec, const std::vector<FrameRecord>& train);

  double base_ms(const FeatureVector& f) const;  // the model alone (a linear model may go negative)
  double predict_ms(const FeatureVector& f) const { return spec_.floor ? std::max(floor_ms_, base_ms(f)) : base_ms(f); }
  const ModelSpec& spec() const { return spec_; }  // with the log offsets fixed
  const model::OlsFit& fit_result() const { return fit_; }
  double floor_ms() const { return floor_ms_; }
  double train_r2() const { return train_r2_; }  // on milliseconds, with the floor

 private:
  ModelSpec spec_;
  model::OlsFit fit_;
  double floor_ms_ = 0, train_r2_ = 0;
};

// R^2 = 1 - SS_res / SS_tot on the values given (milliseconds here); median of |p - m| / m.
double median_relative_error(const std::vector<double>& measured, const std::vector<double>& predicted);

// Leave-one-out R^2 (milliseconds, floor applied) of a spec on the training frames: from the hat matrix for
// the OLS forms, by refitting for the non-negative form.
double loo_r2(const ModelSpec& spec, const std::vector<FrameRecord>& train);

// Forward selection by leave-one-out R^2: starting from `start`, add the candidate that raises it most
// while the gain is at least min_gain and there are at most max_terms terms. A candidate is one term or
// a block of terms that enter together (candidate_blocks).
struct SelectionStep {
  std::string term;  // added ("" for the starting set); a block's terms joined by "+"
  double loo_r2 = 0;
};
struct Selection {
  ModelSpec spec;
  std::vector<SelectionStep> path;
};
Selection select_terms(ModelSpec start, const std::vector<std::vector<Term>>& candidates, const std::vector<FrameRecord>& train,
                       int max_terms = 6, double min_gain = 0.01);
Selection select_terms(ModelSpec start, const std::vector<Term>& candidates, const std::vector<FrameRecord>& train,
                       int max_terms = 6, double min_gain = 0.01);

// Whether the non-negative form can take a term: plain amounts only (no log, no rotation angle).
bool nonnegative_term(const Term& term);

// Candidate terms of a form: log - every feature plain and (except rotations) as a log term; linear -
// every feature; nonnegative - the features that measure work or coverage (no rotations, no log terms).
std::vector<Term> candidate_terms(Form form = Form::Log);
// The candidates of select_terms for a form: each of candidate_terms on its own, and the samples split by
// the view's axis (est_samples_x, _y, _z) as one block. The per-sample cost depends on the direction of
// the view (memory strides), and the three shares only say so together: one alone gains little, so
// forward selection one term at a time never took them (boston_teapot, docs/measurements.md).
std::vector<std::vector<Term>> candidate_blocks(Form form = Form::Log);

// The thesis's plain OLS on rotation x/y, depth, footprint and alpha, without floor (the baseline).
ModelSpec thesis_spec();

}  // namespace volperf::frame
