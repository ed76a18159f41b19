#pragma once
// The model interface every planner model implements, and the registry that names them.
//
// A model is fitted on rows of a Dataset and then predicts milliseconds for any (device, workload)
// pair, including ones that are not in the data (a catalog GPU, a new volume), or answers NaN where
// its form cannot (a per-workload model asked about an unseen workload). Feature sets are chosen
// inside fit() by cross-validation on the training rows only, using the scheme the caller names, so
// an outer cross-validation never selects on its test fold.
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "model/dataset.hpp"

namespace volperf::model {

enum class Scheme {
  // The CLI and reports call the first two `logo` and `lovo` (report logo|lovo).
  UnseenGpu,     // leave one GPU (device) out: the unseen-GPU question
  UnseenVolume,  // leave one workload out: a collected volume, or an imported table's workload (one
                 // kernel at one size); the unseen-volume question
  Transfer,  // devices of one type predicted from another (CPU to GPU): each fold holds out the
             // target-type timings of one workload, so the workload is known on source devices only
};
std::string to_string(Scheme scheme);

// What one whole-dataset computation costs once instead of once per fold (e.g. nearest-gpu's
// neighbour order of all devices): shared by the folds of one cross-validation, thread-safe.
class FoldMemo {
 public:
  // Makes the item on first use; a thread asking for another key meanwhile does not wait for it.
  template <class T>
  std::shared_ptr<const T> get(const std::string& key, const std::function<std::shared_ptr<const T>()>& make) {
    std::shared_ptr<Slot> slot;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& s = items_[key];
      if (!s) s = std::make_shared<Slot>();
      slot = s;
    }
    std::call_once(slot->once, [&] { slot->value = make(); });
    return std::static_pointer_cast<const T>(slot->value);
  }

 private:
  struct Slot {
    std::once_flag once;
    std::shared_ptr<const void> value;
  };
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Slot>> items_;
};

struct FitContext {
  FitContext() = default;
  FitContext(Scheme scheme) : selection(scheme) {}  // NOLINT: a scheme is a context (fit(data, rows, {scheme}))
  Scheme selection = Scheme::UnseenGpu;  // the inner cross-validation that chooses features
  // Transfer: the device types trained from and predicted (Device::device_type).
  std::string from_type = "cpu", to_type = "gpu";
  // Every inner fold refitted from scratch instead of the shortcuts (rank updates, cached designs):
  // slow, for the tests that check the shortcuts give the same answers.
  bool exact_refits = false;
  bool intervals = true;  // keep the inner errors intervals are made of (the ablation needs none)
  // UnseenGpu: hold out every GPU of one architecture at once (leave one architecture out, the error a buyer
  // of the next generation meets), in the outer and the inner folds alike; a GPU without an architecture is
  // its own group. Every fold is then refitted from scratch (the shortcuts assume one GPU per group).
  bool by_architecture = false;
  std::shared_ptr<FoldMemo> memo;  // set by cross_validate; null when fitting outside one
  // Set by cross_validate for the fit of an outer fold: every row of the cross-validation and the
  // group (group_of) its fold holds out, so inner folds can be answered from one fit of all rows.
  std::shared_ptr<const std::vector<std::size_t>> cv_rows;
  int outer_group = -1;
};

class Model {
 public:
  virtual ~Model() = default;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  // The features the model may use (fixed ones, or the pool cross-validation chooses from).
  virtual std::vector<std::string> feature_set() const = 0;
  // Whether its form can predict at all under this scheme (a per-workload model cannot do UnseenVolume).
  virtual bool handles(Scheme scheme) const = 0;
  virtual void fit(const Dataset& data, const std::vector<std::size_t>& rows, const FitContext& context) = 0;
  // Milliseconds, or NaN where the fitted model has nothing to say about this pair.
  virtual double predict_ms(const Device& device, const Workload& workload) const = 0;
  virtual std::vector<std::string> kept_features() const = 0;
  // R^2 on the training rows, in the space the model is fitted in (ms, or log ms for log models).
  virtual double train_r2() const = 0;
  // log(measured / predicted) of the held-out predictions of the inner cross-validation that chose
  // the fitted configuration, on the training rows only: what the intervals of the outer predictions
  // are made of. Empty when the model keeps none; cross_validate then runs a plain inner one.
  virtual std::vector<double> inner_log_errors() const { return {}; }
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
