#pragma once
// The model interface every planner model implements, and the registry that names them.
//
// A model is fitted on rows of a Dataset and then predicts milliseconds for any (device, workload)
// pair, including ones that are not in the data (a catalog GPU, a new volume), or answers NaN where
// its form cannot (a per-workload model asked about an unseen workload). Feature sets are chosen
// inside fit() by cross-validation on the training rows only, using the scheme the caller names, so
// an outer cross-validation never selects on its test fold.
#include <memory>
#include <string>
#include <vector>

#include "model/dataset.hpp"

namespace volperf::model {

enum class Scheme {
  Logo,  // leave one GPU (device) out: the unseen-GPU question
  Lovo,  // leave one volume (workload) out: the unseen-input question
};
std::string to_string(Scheme scheme);

struct FitContext {
  Scheme selection = Scheme::Logo;  // the inner cross-validation that chooses features
};

class Model {
 public:
  virtual ~Model() = default;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  // The features the model may use (fixed ones, or the pool cross-validation chooses from).
  virtual std::vector<std::string> feature_set() const = 0;
  // Whether its form can predict at all under this scheme (a per-workload model cannot do Lovo).
  virtual bool handles(Scheme scheme) const = 0;
  virtual void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext& context) = 0;
  // Milliseconds, or NaN where the fitted model has nothing to say about this pair.
  virtual double predict_ms(const Device& device, const Workload& workload) const = 0;
  virtual std::vector<std::string> kept_features() const = 0;
  // R^2 on the training rows, in the space the model is fitted in (ms, or log ms for log models).
  virtual double train_r2() const = 0;
};

struct ModelInfo {
  std::string name, description;
  bool thesis = false;    // one of the thesis's two models, reproduced as described
  bool baseline = false;  // the naive reference
};

const std::vector<ModelInfo>& model_catalog();
std::vector<std::string> model_names();
// Throws std::invalid_argument naming the known models when the name is unknown.
std::unique_ptr<Model> make_model(const std::string& name);

}  // namespace volperf::model
