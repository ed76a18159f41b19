#include "frame/model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/stats.hpp"
#include "core/util.hpp"
#include "model/nnls.hpp"
#include "model/selection.hpp"

namespace volperf::frame {

std::string Term::name() const { return log ? "log(" + feature_names()[feature] + ")" : feature_names()[feature]; }

double Term::value(const FeatureVector& f) const { return log ? std::log(std::max(0.0, f[feature]) + offset) : f[feature]; }

Term parse_term(const std::string& text) {
  Term t;
  std::string name = text;
  if (text.size() > 5 && text.rfind("log(", 0) == 0 && text.back() == ')') {
    t.log = true;
    name = text.substr(4, text.size() - 5);
  }
  t.feature = feature_index(name);
  if (t.feature < 0) throw std::invalid_argument("unknown feature '" + name + "'");
  return t;
}

std::string to_string(Form form) {
  return form == Form::Log ? "log" : form == Form::Linear ? "linear" : "nonnegative";
}

Form parse_form(const std::string& text) {
  for (Form f : {Form::Linear, Form::Log, Form::NonNegative})
    if (to_string(f) == text) return f;
  throw std::invalid_argument("unknown model form '" + text + "'; expected linear, log or nonnegative");
}

namespace {

Eigen::MatrixXd design(const std::vector<Term>& terms, const std::vector<FrameRecord>& rows) {
  Eigen::MatrixXd x(Eigen::Index(rows.size()), Eigen::Index(terms.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < terms.size(); ++j) x(Eigen::Index(i), Eigen::Index(j)) = terms[j].value(rows[i].features);
  return x;
}

Eigen::VectorXd target(Form form, const std::vector<FrameRecord>& rows) {
  Eigen::VectorXd y(Eigen::Index(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) y[Eigen::Index(i)] = form == Form::Log ? std::log(rows[i].ms) : rows[i].ms;
  return y;
}

// Log offsets from the training frames: 1 % of the largest value (1e-6 when all are zero).
std::vector<Term> with_offsets(std::vector<Term> terms, const std::vector<FrameRecord>& train) {
  for (Term& t : terms) {
    if (!t.log) continue;
    double hi = 0;
    for (const auto& r : train) hi = std::max(hi, r.features[t.feature]);
    t.offset = hi > 0 ? 0.01 * hi : 1e-6;
  }
  return terms;
}

double training_floor(const std::vector<FrameRecord>& train) {
  double lo = INFINITY;
  for (const auto& r : train) lo = std::min(lo, r.ms);
  return floor_fraction * lo;
}

std::vector<std::string> term_names(const std::vector<Term>& terms) {
  std::vector<std::string> out;
  for (const auto& t : terms) out.push_back(t.name());
  return out;
}

// NNLS with the intercept as a constrained column of ones, reported in OlsFit's shape (intercept first;
// a coefficient held at zero is marked aliased, with no standard error).
model::OlsFit fit_nonnegative(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const std::vector<std::string>& names) {
  Eigen::MatrixXd a(x.rows(), x.cols() + 1);
  a.col(0).setOnes();
  a.rightCols(x.cols()) = x;
  std::vector<std::string> all = {"(intercept)"};
  all.insert(all.end(), names.begin(), names.end());
  const model::NnlsFit nn = model::fit_nnls(a, y, all);
  model::OlsFit f;
  f.names = all;
  f.coefficients = nn.coefficients;
  f.std_errors = Eigen::VectorXd::Constant(a.cols(), NAN);
  f.aliased.assign(std::size_t(a.cols()), true);
  for (Eigen::Index j = 0, k = 0; j < a.cols(); ++j)
    if (nn.free[std::size_t(j)]) {
      f.aliased[std::size_t(j)] = false;
      f.std_errors[j] = nn.passive.std_errors[k++];
    } else {
      f.warnings.push_back(all[std::size_t(j)] + " held at 0 by the non-negativity constraint");
    }
  f.rows = a.rows();
  f.rank = nn.passive.rank;
  f.df_residual = a.rows() - f.rank;
  f.condition_number = nn.passive.condition_number;
  f.fitted = a * f.coefficients;
  f.residuals = y - f.fitted;
  f.r_squared = stats::r_squared(std::vector<double>(y.data(), y.data() + y.size()),
                                 std::vector<double>(f.fitted.data(), f.fitted.data() + f.fitted.size()));
  f.residual_sd = f.df_residual > 0 ? std::sqrt(f.residuals.squaredNorm() / double(f.df_residual)) : NAN;
  for (const auto& w : nn.passive.warnings) f.warnings.push_back(w);
  if (!nn.converged) f.warnings.push_back("non-negative least squares stopped at its iteration limit before the optimality conditions held");
  return f;
}

model::OlsFit fit_form(Form form, const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const std::vector<std::string>& names) {
  return form == Form::NonNegative ? fit_nonnegative(x, y, names) : model::fit_ols(x, y, names);
}

}  // namespace

FramePredictor FramePredictor::fit(const ModelSpec& spec, const std::vector<FrameRecord>& train) {
  if (train.size() < spec.terms.size() + 2)
    throw std::invalid_argument("model '" + spec.name + "' needs at least " + std::to_string(spec.terms.size() + 2) +
                                " training frames, got " + std::to_string(train.size()));
  if (spec.form == Form::NonNegative)
    for (const Term& t : spec.terms)
      if (!nonnegative_term(t))
        throw std::invalid_argument("the non-negative form takes amounts only, not '" + t.name() + "'");
  FramePredictor p;
  p.spec_ = spec;
  p.spec_.terms = with_offsets(spec.terms, train);
  p.fit_ = fit_form(spec.form, design(p.spec_.terms, train), target(spec.form, train), term_names(p.spec_.terms));
  p.floor_ms_ = training_floor(train);
  std::vector<double> measured, predicted;
  for (const auto& r : train) {
    measured.push_back(r.ms);
    predicted.push_back(p.predict_ms(r.features));
  }
  p.train_r2_ = stats::r_squared(measured, predicted);
  return p;
}

double FramePredictor::base_ms(const FeatureVector& f) const {
  const Eigen::Index k = Eigen::Index(spec_.terms.size());
  Eigen::RowVectorXd x(k);
  for (Eigen::Index j = 0; j < k; ++j) x[j] = spec_.terms[std::size_t(j)].value(f);
  const double v = fit_.predict(x);
  return spec_.form == Form::Log ? std::exp(v) : v;
}

double median_relative_error(const std::vector<double>& m, const std::vector<double>& p) {
  std::vector<double> e;
  for (std::size_t i = 0; i < m.size(); ++i) e.push_back(std::abs(p[i] - m[i]) / m[i]);
  return e.empty() ? NAN : stats::median(e);
}

double loo_r2(const ModelSpec& spec, const std::vector<FrameRecord>& train) {
  if (train.size() < spec.terms.size() + 3) return -INFINITY;
  const auto terms = with_offsets(spec.terms, train);
  const Eigen::MatrixXd x = design(terms, train);
  const Eigen::VectorXd y = target(spec.form, train);
  Eigen::VectorXd loo(y.size());
  if (spec.form == Form::NonNegative) {
    // No hat-matrix shortcut under constraints: refit without each row (70 small NNLS fits).
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      Eigen::MatrixXd xi(x.rows() - 1, x.cols());
      Eigen::VectorXd yi(y.size() - 1);
      for (Eigen::Index r = 0, k = 0; r < y.size(); ++r)
        if (r != i) {
          xi.row(k) = x.row(r);
          yi[k++] = y[r];
        }
      loo[i] = fit_nonnegative(xi, yi, term_names(terms)).predict(x.row(i));
    }
  } else {
    loo = model::loo_predictions(x, y);
  }
  const double floor = training_floor(train);
  std::vector<double> measured, predicted;
  for (std::size_t i = 0; i < train.size(); ++i) {
    double v = spec.form == Form::Log ? std::exp(loo[Eigen::Index(i)]) : loo[Eigen::Index(i)];
    if (spec.floor) v = std::max(floor, v);
    measured.push_back(train[i].ms);
    predicted.push_back(v);
  }
  const double r2 = stats::r_squared(measured, predicted);
  return std::isfinite(r2) ? r2 : -INFINITY;
}

Selection select_terms(ModelSpec start, const std::vector<std::vector<Term>>& candidates, const std::vector<FrameRecord>& train,
                       int max_terms, double min_gain) {
  Selection s;
  // model::forward_path minimises, so the score is -R^2; an empty start takes any first term with a finite R^2.
  const double start_r2 = start.terms.empty() ? -INFINITY : loo_r2(start, train);
  if (!start.terms.empty()) s.path.push_back({"", start_r2});
  auto with = [&](const std::vector<std::size_t>& chosen) {
    ModelSpec trial = start;
    for (std::size_t i : chosen) trial.terms.insert(trial.terms.end(), candidates[i].begin(), candidates[i].end());
    return trial;
  };
  auto uses = [](const std::vector<Term>& terms, int feature) {
    return std::any_of(terms.begin(), terms.end(), [&](const Term& t) { return t.feature == feature; });
  };
  const std::size_t room = int(start.terms.size()) < max_terms ? std::size_t(max_terms) - start.terms.size() : 0;
  const model::ForwardPath path = model::forward_path(
      candidates.size(), -start_r2, room,
      [&](const std::vector<std::size_t>& chosen) { return -loo_r2(with(chosen), train); },
      [&](const std::vector<std::size_t>& chosen, std::size_t i) {  // one form per feature, at most max_terms terms
        const ModelSpec so_far = with(chosen);
        if (so_far.terms.size() + candidates[i].size() > std::size_t(std::max(0, max_terms))) return false;
        return std::none_of(candidates[i].begin(), candidates[i].end(), [&](const Term& t) { return uses(so_far.terms, t.feature); });
      },
      min_gain);
  for (std::size_t k = 0; k < path.chosen.size(); ++k) {
    std::vector<std::string> names;
    for (const Term& t : candidates[path.chosen[k]]) names.push_back(t.name());
    s.path.push_back({util::join(names, "+"), -path.scores[k]});
  }
  s.spec = with(path.chosen);
  return s;
}

Selection select_terms(ModelSpec start, const std::vector<Term>& candidates, const std::vector<FrameRecord>& train,
                       int max_terms, double min_gain) {
  std::vector<std::vector<Term>> singles;
  for (const Term& t : candidates) singles.push_back({t});
  return select_terms(std::move(start), singles, train, max_terms, min_gain);
}

bool nonnegative_term(const Term& t) { return !t.log && t.feature != RotX && t.feature != RotY; }

std::vector<Term> candidate_terms(Form form) {
  std::vector<Term> out;
  for (int f = 0; f < feature_count; ++f) {
    const bool rotation = f == RotX || f == RotY;
    if (form == Form::NonNegative) {
      // Rotations are angles, not amounts; alpha and depth make frames faster or slower depending on the
      // volume, so a sign constraint on them would be arbitrary.
      if (!rotation && f != Alpha && f != Depth && f != Distance) out.push_back({f, false});
      continue;
    }
    // In log form a plain term is an exponential factor: fine for bounded features (angles, fractions,
    // alpha, depth), but for an unbounded amount of work it extrapolates explosively beyond the
    // training range (on neghip, exp(0.09 x est_samples) overpredicted the largest test frames by 37 %),
    // so amounts enter the log form only as power laws.
    const bool amount = f == EstSamples || f == EstSamplesErt || f == EstBrickSteps || f == EstComposited ||
                        f == EstSampleSpread || f == EstSamplesX || f == EstSamplesY || f == EstSamplesZ || f == EstSamplesBusiest ||
                        f == Megapixels;
    if (!(form == Form::Log && amount)) out.push_back({f, false});
    if (form == Form::Log && !rotation) out.push_back({f, true});
  }
  return out;
}

std::vector<std::vector<Term>> candidate_blocks(Form form) {
  std::vector<std::vector<Term>> out;
  for (const Term& t : candidate_terms(form)) out.push_back({t});
  const bool log = form == Form::Log;
  out.push_back({{EstSamplesX, log}, {EstSamplesY, log}, {EstSamplesZ, log}});
  return out;
}

ModelSpec thesis_spec() {
  return {"thesis-ols", Form::Linear, {{RotX}, {RotY}, {Depth}, {Footprint}, {Alpha}}, false};
}

}  // namespace volperf::frame
