#pragma once
// Cross-validations the planner needs on every query, computed once per training data and kept in the
// database (table plan_cache, schema 0006). The key is a fingerprint of the model, the question, this
// build and every training row with its features, so any new timing, merge or rebuild misses the cache
// and recomputes; a database that cannot be written is simply not cached into.
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "model/model.hpp"
#include "store/database.hpp"

namespace volperf::plan {

struct CrossValidated {
  std::string model;
  model::Scheme scheme = model::Scheme::UnseenGpu;
  std::size_t rows = 0, predicted = 0;
  double median_rel_error = model::missing, mean_rel_error = model::missing;
  double coverage_80 = model::missing;  // held-out rows inside their inner-fold 80 % interval
  double cv_ms = 0;                 // wall time of the cross-validation when it was computed
  std::vector<double> log_errors;   // sorted held-out log(measured / predicted), predictions > 0 only
  bool from_cache = false;
};

// FNV-1a 64 of the cache format, this build, the model, the scheme and the data (hex).
std::string fingerprint(const model::Dataset& data, const std::string& model, const model::FitContext& context);

// The volume step's extrapolation validation (model/extrapolation.hpp): each held-out log error with the
// size ratio it was made at, sorted by ratio.
struct Extrapolated {
  std::string model;
  std::vector<double> ratios, log_errors;
  std::size_t fits = 0;  // when computed now (0 from the cache)
  double median_rel_error = model::missing;
  double coverage_80 = model::missing;  // held-out rows inside their fit's inner 80 % interval
  double cv_ms = 0;
  bool from_cache = false;
};

class CvCache {
 public:
  // `writable`: store new results (otherwise only read what is there).
  CvCache(const store::Database& db, bool writable) : db_(db), writable_(writable) {}

  // The cross-validation of `model` on `data` under `scheme`, from the cache or computed (and stored,
  // replacing the previous row of the same model, scheme and data_kind).
  CrossValidated get(const std::string& model, const model::Dataset& data, model::Scheme scheme,
                     const std::string& data_kind);
  CrossValidated get(const std::string& model, const model::Dataset& data, const model::FitContext& context,
                     const std::string& data_kind);
  // model::leave_larger_out of `model` on `data` with the default caps, from the cache or computed.
  Extrapolated extrapolation(const std::string& model, const model::Dataset& data, const std::string& data_kind);

 private:
  const store::Database& db_;
  bool writable_;
  bool has_table_ = true;
};

}  // namespace volperf::plan
