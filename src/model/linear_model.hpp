#pragma once
// Models that are one OLS fit (or one per workload) on named features: the thesis's two models and
// the log-time models that improve on them.
#include <map>
#include <optional>

#include "model/features.hpp"
#include "model/model.hpp"
#include "model/ols.hpp"

namespace volperf::model {

struct LinearSpec {
  std::string name, description;
  bool log_time = false;  // fit log(time): predictions are exp(.), never negative
  enum class Pool {
    All,             // one fit across devices and workloads (the thesis's unseen-volume model)
    PerWorkload,     // one fit per workload across devices (the thesis's unseen-GPU model)
    AbsorbWorkload,  // one effect per workload, shared device terms: time = work(w) x speed(d)
    AbsorbFamily,    // one effect per workload family, shared terms (sizes within a family differ)
  } pool = Pool::All;
  std::vector<std::string> mandatory;   // always in the model
  std::vector<std::string> candidates;  // chosen by inner cross-validation; empty = fixed features
};

class LinearModel : public Model {
 public:
  explicit LinearModel(LinearSpec spec) : spec_(std::move(spec)) {}
  std::string name() const override { return spec_.name; }
  std::string description() const override { return spec_.description; }
  std::vector<std::string> feature_set() const override;
  bool handles(Scheme scheme) const override;
  void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext& context) override;
  double predict_ms(const Device& device, const Workload& workload) const override;
  std::vector<std::string> kept_features() const override { return kept_; }
  double train_r2() const override { return train_r2_; }
  std::vector<double> inner_log_errors() const override { return inner_errors_; }

  // Fits exactly these features (no selection); used by fit() and by the ablation table.
  void fit_features(const Dataset& data, const std::vector<std::size_t>& rows, const std::vector<std::string>& features);
  // Inner cross-validated predictions of a feature set on these rows (the rows that are held out in
  // some fold, in order), and their median relative error.
  struct Held {
    std::vector<double> predicted, measured;
  };
  Held cv_predictions(const Dataset& data, const std::vector<std::size_t>& rows,
                      const std::vector<std::string>& features, const FitContext& context) const;
  double cv_score(const Dataset& data, const std::vector<std::size_t>& rows, const std::vector<std::string>& features,
                  const FitContext& context) const;

 private:
  struct Part {
    Design design;
    OlsFit fit;
    std::map<std::string, int> group;  // absorbed effect id by workload key or family
    double tss = 0;                    // total sum of squares of the fitted target
  };
  std::optional<int> group_id(const Part& part, const Workload& w) const;
  std::string group_key(const Workload& w) const;
  bool absorbing() const { return spec_.pool == LinearSpec::Pool::AbsorbWorkload || spec_.pool == LinearSpec::Pool::AbsorbFamily; }
  // Absorbed effect ids of these rows in order of first appearance (ids: by group key, filled if given).
  std::vector<int> absorbed_ids(const Dataset& data, const std::vector<std::size_t>& rows,
                                std::map<std::string, int>* ids = nullptr) const;
  // cv_predictions of an outer fold's training rows from one fit of all rows of the cross-validation
  // (linear_cv.cpp); nullopt where that cannot answer every inner fold.
  std::optional<Held> pair_predictions(const Dataset& data, const std::vector<std::size_t>& rows,
                                       const std::vector<std::string>& features, const FitContext& context) const;
  // The fit of a feature set on every row of the cross-validation that pair_values answers from
  // (linear_cv.cpp), made once per cross-validation.
  struct PairParts;
  std::shared_ptr<const PairParts> pair_parts(const Dataset& data, const std::vector<std::string>& features,
                                              const FitContext& context) const;
  // Whether the last feature leaves the shared fit's column space (its rank, in every part) as the
  // others span it: then the inner predictions, so the score, are those of the features before it, and
  // forward selection need not score it (it cannot gain on them). False where that is not known.
  bool adds_no_column(const Dataset& data, const std::vector<std::string>& features, const FitContext& context) const;
  // The same in the fitted space (log ms for log models; NaN: no prediction), in an order of its own
  // (the scores and intervals made of them do not depend on it). False as nullopt above.
  // errors: the values are the relative errors instead (measured stays empty), for cv_score.
  bool pair_values(const Dataset& data, const std::vector<std::size_t>& rows, const std::vector<std::string>& features,
                   const FitContext& context, std::vector<double>& values, std::vector<double>& measured,
                   bool errors = false) const;
  std::optional<Part> fit_part(const Dataset& data, const std::vector<std::size_t>& rows,
                               const std::vector<std::string>& features, const FeatureColumns* columns) const;
  // fit_features with feature values from shared columns (null: derived by name).
  void fit_features(const Dataset& data, const std::vector<std::size_t>& rows, const std::vector<std::string>& features,
                    const FeatureColumns* columns);

  LinearSpec spec_;
  std::vector<std::string> kept_;
  std::map<std::string, Part> parts_;  // "" for pooled fits, workload key for per-workload fits
  double train_r2_ = missing;
  std::vector<double> inner_errors_;
};

// "source\x1fname": how models key a workload independently of dataset indices.
std::string workload_key(const Workload& w);

}  // namespace volperf::model
